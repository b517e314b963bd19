<?xml version="1.0" encoding="utf-8"?>
<!-- Darkroom's tennis court: an outdoor hard court (standard dimensions: 23.77 m x 10.97 m doubles,
     8.23 m singles, service lines 6.40 m from the net) in sun and sky, with a covered stand beside
     it. What it is for: a scene of extreme dynamic range for the tone-mapping experiment (issue
     12): white lines in full sun (a directional emitter of irradiance $sun, default 300, against a
     sky of radiance ~0.3-1.2) beside seats in the deep shadow under the stand's roof, lit only by
     the sky seen through the stand's open front. It tests directional + envmap lighting, cubes,
     cylinders, disks, thin rectangles above a surface, and a mask BSDF with a checkerboard opacity
     (the net). The sky is scenes/textures/clear_sky.exr (made by Darkroom's hdrgen --latlong).
     Coordinates: metres, y up, the net along x at z = 0, the stand beyond the +x side of the court.
     Parameters: -D resx=1280 -D resy=720 -D spp=256 -D sun=1000 -D depth=8. -->
<scene version="3.0.0">
	<default name="resx" value="640"/>
	<default name="resy" value="360"/>
	<default name="spp" value="128"/>
	<default name="sun" value="300"/>
	<default name="depth" value="6"/>

	<integrator type="path">
		<integer name="max_depth" value="$depth"/>
	</integrator>

	<sensor type="perspective">
		<float name="fov" value="62"/>
		<string name="fov_axis" value="x"/>
		<transform name="to_world">
			<lookat origin="-15, 3.2, -14" target="5, 1.2, 1.5" up="0, 1, 0"/>
		</transform>
		<!-- independent: every low-discrepancy <sampler> type is rendered with our Sobol points
		     but warns; `render --sampler sobol` picks Sobol without a warning. -->
		<sampler type="sobol">
			<integer name="sample_count" value="$spp"/>
		</sampler>
		<film type="hdrfilm">
			<integer name="width" value="$resx"/>
			<integer name="height" value="$resy"/>
			<rfilter type="box"/>
		</film>
	</sensor>

	<!-- Sun from behind the stand, 50 degrees up: the roof's shadow covers the seats and reaches
	     the court's edge. The sky carries no sun disk of its own. -->
	<emitter type="directional">
		<vector name="direction" x="-0.5454" y="-0.766" z="-0.3401"/>
		<rgb name="irradiance" value="$sun"/>
	</emitter>
	<emitter type="envmap">
		<string name="filename" value="textures/clear_sky.exr"/>
	</emitter>

	<bsdf type="diffuse" id="court">
		<rgb name="reflectance" value="0.07, 0.16, 0.32"/>
	</bsdf>
	<bsdf type="diffuse" id="surround">
		<rgb name="reflectance" value="0.1, 0.26, 0.12"/>
	</bsdf>
	<bsdf type="diffuse" id="grass">
		<rgb name="reflectance" value="0.12, 0.2, 0.08"/>
	</bsdf>
	<bsdf type="diffuse" id="line">
		<rgb name="reflectance" value="0.85"/>
	</bsdf>
	<bsdf type="roughplastic" id="post">
		<rgb name="diffuse_reflectance" value="0.03, 0.12, 0.05"/>
		<float name="alpha" value="0.2"/>
	</bsdf>
	<bsdf type="roughplastic" id="seat">
		<rgb name="diffuse_reflectance" value="0.5, 0.08, 0.06"/>
		<float name="alpha" value="0.3"/>
	</bsdf>
	<bsdf type="diffuse" id="concrete">
		<rgb name="reflectance" value="0.45, 0.43, 0.4"/>
	</bsdf>
	<bsdf type="twosided" id="roof">
		<bsdf type="diffuse">
			<rgb name="reflectance" value="0.6"/>
		</bsdf>
	</bsdf>

	<!-- Ground: grass around, the green run-off (6.40 m behind the baselines, 3.66 m beside the
	     sidelines), the blue court 5 mm above it -->
	<shape type="rectangle">
		<transform name="to_world">
			<scale value="200"/>
			<rotate x="1" angle="-90"/>
			<translate y="-0.005"/>
		</transform>
		<ref id="grass"/>
	</shape>
	<shape type="rectangle">
		<transform name="to_world">
			<scale x="9.145" y="18.285"/>
			<rotate x="1" angle="-90"/>
		</transform>
		<ref id="surround"/>
	</shape>
	<shape type="rectangle">
		<transform name="to_world">
			<scale x="5.485" y="11.885"/>
			<rotate x="1" angle="-90"/>
			<translate y="0.005"/>
		</transform>
		<ref id="court"/>
	</shape>

	<!-- Court lines, 5 cm wide (baselines 10 cm), inside the court dimensions, 1 cm above the surface -->
	<shape type="rectangle"><!-- baseline z=-11.885 -->
		<transform name="to_world">
			<scale x="5.485" y="0.05"/>
			<rotate x="1" angle="-90"/>
			<translate x="0" y="0.01" z="-11.84"/>
		</transform>
		<ref id="line"/>
	</shape>
	<shape type="rectangle"><!-- baseline z=11.885 -->
		<transform name="to_world">
			<scale x="5.485" y="0.05"/>
			<rotate x="1" angle="-90"/>
			<translate x="0" y="0.01" z="11.84"/>
		</transform>
		<ref id="line"/>
	</shape>
	<shape type="rectangle"><!-- doubles sideline x=-5.485 -->
		<transform name="to_world">
			<scale x="0.025" y="11.88"/>
			<rotate x="1" angle="-90"/>
			<translate x="-5.46" y="0.01" z="0"/>
		</transform>
		<ref id="line"/>
	</shape>
	<shape type="rectangle"><!-- doubles sideline x=5.485 -->
		<transform name="to_world">
			<scale x="0.025" y="11.88"/>
			<rotate x="1" angle="-90"/>
			<translate x="5.46" y="0.01" z="0"/>
		</transform>
		<ref id="line"/>
	</shape>
	<shape type="rectangle"><!-- singles sideline x=-4.115 -->
		<transform name="to_world">
			<scale x="0.025" y="11.88"/>
			<rotate x="1" angle="-90"/>
			<translate x="-4.09" y="0.01" z="0"/>
		</transform>
		<ref id="line"/>
	</shape>
	<shape type="rectangle"><!-- singles sideline x=4.115 -->
		<transform name="to_world">
			<scale x="0.025" y="11.88"/>
			<rotate x="1" angle="-90"/>
			<translate x="4.09" y="0.01" z="0"/>
		</transform>
		<ref id="line"/>
	</shape>
	<shape type="rectangle"><!-- service line z=-6.4 -->
		<transform name="to_world">
			<scale x="4.115" y="0.025"/>
			<rotate x="1" angle="-90"/>
			<translate x="0" y="0.01" z="-6.4"/>
		</transform>
		<ref id="line"/>
	</shape>
	<shape type="rectangle"><!-- service line z=6.4 -->
		<transform name="to_world">
			<scale x="4.115" y="0.025"/>
			<rotate x="1" angle="-90"/>
			<translate x="0" y="0.01" z="6.4"/>
		</transform>
		<ref id="line"/>
	</shape>
	<shape type="rectangle"><!-- centre service line -->
		<transform name="to_world">
			<scale x="0.025" y="6.4"/>
			<rotate x="1" angle="-90"/>
			<translate x="0" y="0.01" z="0"/>
		</transform>
		<ref id="line"/>
	</shape>
	<shape type="rectangle"><!-- centre mark z=-11.885 -->
		<transform name="to_world">
			<scale x="0.025" y="0.05"/>
			<rotate x="1" angle="-90"/>
			<translate x="0" y="0.01" z="-11.84"/>
		</transform>
		<ref id="line"/>
	</shape>
	<shape type="rectangle"><!-- centre mark z=11.885 -->
		<transform name="to_world">
			<scale x="0.025" y="0.05"/>
			<rotate x="1" angle="-90"/>
			<translate x="0" y="0.01" z="11.84"/>
		</transform>
		<ref id="line"/>
	</shape>

	<!-- The net: 12.8 m between the posts, 0.914 m high (no sag), a dark cord mesh as a mask whose
	     opacity is a checkerboard of 5 cm checks (mostly holes), from 3 cm above the court up to
	     a white band of 5 cm (the two meet: overlapping coplanar faces would leave which one a
	     ray sees to the order Embree happens to test them in) -->
	<shape type="rectangle">
		<transform name="to_world">
			<scale x="6.399" y="0.417"/>
			<translate y="0.447"/>
		</transform>
		<bsdf type="mask">
			<texture type="checkerboard" name="opacity">
				<rgb name="color0" value="0.85"/>
				<rgb name="color1" value="0.15"/>
				<transform name="to_uv">
					<scale x="128" y="9"/>
				</transform>
			</texture>
			<bsdf type="twosided">
				<bsdf type="diffuse">
					<rgb name="reflectance" value="0.03"/>
				</bsdf>
			</bsdf>
		</bsdf>
	</shape>
	<shape type="rectangle">
		<transform name="to_world">
			<scale x="6.399" y="0.025"/>
			<translate y="0.889"/>
		</transform>
		<bsdf type="twosided">
			<ref id="line"/>
		</bsdf>
	</shape>
	<!-- Net posts, 0.914 m outside the doubles sidelines -->
	<shape type="cylinder"><!-- net post -->
		<point name="p0" x="-6.399" y="0" z="0"/>
		<point name="p1" x="-6.399" y="1.07" z="0"/>
		<float name="radius" value="0.05"/>
		<ref id="post"/>
	</shape>
	<shape type="cylinder"><!-- net post -->
		<point name="p0" x="6.399" y="0" z="0"/>
		<point name="p1" x="6.399" y="1.07" z="0"/>
		<float name="radius" value="0.05"/>
		<ref id="post"/>
	</shape>
	<shape type="disk"><!-- post cap -->
		<transform name="to_world">
			<scale value="0.05"/>
			<rotate x="1" angle="-90"/>
			<translate x="-6.399" y="1.07" z="0"/>
		</transform>
		<ref id="post"/>
	</shape>
	<shape type="disk"><!-- post cap -->
		<transform name="to_world">
			<scale value="0.05"/>
			<rotate x="1" angle="-90"/>
			<translate x="6.399" y="1.07" z="0"/>
		</transform>
		<ref id="post"/>
	</shape>

	<!-- The stand: five rows of seats (blocks stepping up 0.45 m) between a back wall and two side
	     walls, under a roof 5 m up on four columns; open towards the court -->
	<shape type="cube"><!-- seat row 1 -->
		<transform name="to_world">
			<scale x="0.425" y="0.225" z="9"/>
			<translate x="10.43" y="0.225" z="0"/>
		</transform>
		<ref id="seat"/>
	</shape>
	<shape type="cube"><!-- seat row 2 -->
		<transform name="to_world">
			<scale x="0.425" y="0.45" z="9"/>
			<translate x="11.27" y="0.45" z="0"/>
		</transform>
		<ref id="seat"/>
	</shape>
	<shape type="cube"><!-- seat row 3 -->
		<transform name="to_world">
			<scale x="0.425" y="0.675" z="9"/>
			<translate x="12.12" y="0.675" z="0"/>
		</transform>
		<ref id="seat"/>
	</shape>
	<shape type="cube"><!-- seat row 4 -->
		<transform name="to_world">
			<scale x="0.425" y="0.9" z="9"/>
			<translate x="12.98" y="0.9" z="0"/>
		</transform>
		<ref id="seat"/>
	</shape>
	<shape type="cube"><!-- seat row 5 -->
		<transform name="to_world">
			<scale x="0.425" y="1.125" z="9"/>
			<translate x="13.82" y="1.125" z="0"/>
		</transform>
		<ref id="seat"/>
	</shape>
	<shape type="cube"><!-- back wall -->
		<transform name="to_world">
			<scale x="0.125" y="2.5" z="9.5"/>
			<translate x="14.38" y="2.5" z="0"/>
		</transform>
		<ref id="concrete"/>
	</shape>
	<shape type="cube"><!-- side wall -->
		<transform name="to_world">
			<scale x="2.25" y="2.5" z="0.125"/>
			<translate x="12.25" y="2.5" z="-9.625"/>
		</transform>
		<ref id="concrete"/>
	</shape>
	<shape type="cube"><!-- side wall -->
		<transform name="to_world">
			<scale x="2.25" y="2.5" z="0.125"/>
			<translate x="12.25" y="2.5" z="9.625"/>
		</transform>
		<ref id="concrete"/>
	</shape>
	<shape type="cube"><!-- roof -->
		<transform name="to_world">
			<scale x="2.65" y="0.1" z="9.75"/>
			<translate x="11.85" y="5.1" z="0"/>
		</transform>
		<ref id="roof"/>
	</shape>
	<shape type="cylinder"><!-- roof column -->
		<point name="p0" x="9.5" y="0" z="-9.2"/>
		<point name="p1" x="9.5" y="5.0" z="-9.2"/>
		<float name="radius" value="0.08"/>
		<ref id="post"/>
	</shape>
	<shape type="cylinder"><!-- roof column -->
		<point name="p0" x="9.5" y="0" z="-3.1"/>
		<point name="p1" x="9.5" y="5.0" z="-3.1"/>
		<float name="radius" value="0.08"/>
		<ref id="post"/>
	</shape>
	<shape type="cylinder"><!-- roof column -->
		<point name="p0" x="9.5" y="0" z="3.1"/>
		<point name="p1" x="9.5" y="5.0" z="3.1"/>
		<float name="radius" value="0.08"/>
		<ref id="post"/>
	</shape>
	<shape type="cylinder"><!-- roof column -->
		<point name="p0" x="9.5" y="0" z="9.2"/>
		<point name="p1" x="9.5" y="5.0" z="9.2"/>
		<float name="radius" value="0.08"/>
		<ref id="post"/>
	</shape>
</scene>
