<?xml version="1.0" encoding="utf-8"?>
<!-- The report's bathroom, Darkroom's own: a 3 x 2.5 x 4 m room lit through a window in its left
     wall. Outside the window a bright panel (the report's window light, radiance $radiance), and
     behind it the clear sky (an environment map made by `hdrgen --latlong`) and the sun (a
     directional light) that throws a patch of light across the floor. Inside: a mirror over a
     marble counter, a glass ball on the counter, a tiled floor.
     Parameters: -D radiance=30 (the report's 30, 300, 1000, 3000), -D res=480 (width; height 3/4
     of it), -D spp=64, -D depth=8 (at 3 the mirror shows the report's dark-mirror failure),
     -D counter=plain (the counter top diffuse instead of marble). -->
<scene version="3.0.0">
	<default name="radiance" value="30"/>
	<default name="res" value="480"/>
	<default name="height" value="360"/>
	<default name="spp" value="64"/>
	<default name="depth" value="8"/>
	<default name="counter" value="marble"/>

	<integrator type="path">
		<integer name="max_depth" value="$depth"/>
	</integrator>

	<sensor type="perspective">
		<float name="fov" value="62"/>
		<string name="fov_axis" value="x"/>
		<transform name="to_world">
			<lookat origin="1.05, 1.55, 1.85" target="-0.25, 1.05, -1.6" up="0, 1, 0"/>
		</transform>
		<sampler type="sobol">
			<integer name="sample_count" value="$spp"/>
		</sampler>
		<film type="hdrfilm">
			<integer name="width" value="$res"/>
			<integer name="height" value="$height"/>
			<rfilter type="box"/>
		</film>
	</sensor>

	<!-- The counter top's two finishes (-D counter=plain: a diffuse of about the marble's mean,
	     for the chart's Cycles twin, which has no marble texture). -->
	<bsdf type="diffuse" id="marble">
		<texture type="marble" name="reflectance">
			<float name="scale" value="4"/>
		</texture>
	</bsdf>
	<bsdf type="diffuse" id="plain">
		<rgb name="reflectance" value="0.7"/>
	</bsdf>

	<bsdf type="diffuse" id="wall">
		<rgb name="reflectance" value="0.78, 0.76, 0.72"/>
	</bsdf>

	<!-- The room: every surface one-sided, facing in. -->
	<shape type="rectangle" id="floor">
		<transform name="to_world">
			<scale x="1.5" y="2"/>
			<rotate x="1" angle="-90"/>
		</transform>
		<bsdf type="diffuse">
			<texture type="checkerboard" name="reflectance">
				<rgb name="color0" value="0.75, 0.75, 0.72"/>
				<rgb name="color1" value="0.12, 0.16, 0.22"/>
				<transform name="to_uv">
					<scale x="6" y="8"/>
				</transform>
			</texture>
		</bsdf>
	</shape>
	<shape type="rectangle">
		<transform name="to_world">
			<scale x="1.5" y="2"/>
			<rotate x="1" angle="90"/>
			<translate y="2.5"/>
		</transform>
		<ref id="wall"/>
	</shape>
	<shape type="rectangle">
		<transform name="to_world">
			<scale x="1.5" y="1.25"/>
			<translate y="1.25" z="-2"/>
		</transform>
		<ref id="wall"/>
	</shape>
	<shape type="rectangle">
		<transform name="to_world">
			<scale x="1.5" y="1.25"/>
			<rotate y="1" angle="180"/>
			<translate y="1.25" z="2"/>
		</transform>
		<ref id="wall"/>
	</shape>
	<shape type="rectangle">
		<transform name="to_world">
			<scale x="2" y="1.25"/>
			<rotate y="1" angle="-90"/>
			<translate x="1.5" y="1.25"/>
		</transform>
		<ref id="wall"/>
	</shape>
	<!-- The left wall around the window opening (y 1 .. 2, z -1.3 .. -0.1). -->
	<shape type="rectangle">
		<transform name="to_world">
			<scale x="2" y="0.5"/>
			<rotate y="1" angle="90"/>
			<translate x="-1.5" y="0.5"/>
		</transform>
		<ref id="wall"/>
	</shape>
	<shape type="rectangle">
		<transform name="to_world">
			<scale x="2" y="0.25"/>
			<rotate y="1" angle="90"/>
			<translate x="-1.5" y="2.25"/>
		</transform>
		<ref id="wall"/>
	</shape>
	<shape type="rectangle">
		<transform name="to_world">
			<scale x="0.35" y="0.5"/>
			<rotate y="1" angle="90"/>
			<translate x="-1.5" y="1.5" z="-1.65"/>
		</transform>
		<ref id="wall"/>
	</shape>
	<shape type="rectangle">
		<transform name="to_world">
			<scale x="1.05" y="0.5"/>
			<rotate y="1" angle="90"/>
			<translate x="-1.5" y="1.5" z="0.95"/>
		</transform>
		<ref id="wall"/>
	</shape>

	<!-- Outside: the window light, a panel 0.8 m out, below the sun's way in. -->
	<shape type="rectangle">
		<transform name="to_world">
			<scale x="0.9" y="0.8"/>
			<rotate y="1" angle="90"/>
			<translate x="-2.3" y="1.1" z="-0.7"/>
		</transform>
		<bsdf type="diffuse">
			<rgb name="reflectance" value="0"/>
		</bsdf>
		<emitter type="area">
			<rgb name="radiance" value="$radiance"/>
		</emitter>
	</shape>
	<emitter type="envmap">
		<string name="filename" value="textures/clear_sky.exr"/>
		<float name="scale" value="1"/>
	</emitter>
	<emitter type="directional">
		<vector name="direction" x="0.6" y="-0.75" z="-0.15"/>
		<rgb name="irradiance" value="20, 19, 17"/>
	</emitter>

	<!-- The mirror over the counter, on the back wall. -->
	<shape type="rectangle">
		<transform name="to_world">
			<scale x="0.5" y="0.45"/>
			<translate x="0.75" y="1.55" z="-1.99"/>
		</transform>
		<bsdf type="conductor">
			<string name="material" value="none"/>
		</bsdf>
	</shape>
	<!-- The marble counter top. -->
	<shape type="cube">
		<transform name="to_world">
			<scale x="0.7" y="0.05" z="0.3"/>
			<translate x="0.8" y="0.85" z="-1.7"/>
		</transform>
		<ref id="$counter"/>
	</shape>
	<!-- Its cabinet. -->
	<shape type="cube">
		<transform name="to_world">
			<scale x="0.65" y="0.4" z="0.27"/>
			<translate x="0.8" y="0.4" z="-1.72"/>
		</transform>
		<bsdf type="diffuse">
			<rgb name="reflectance" value="0.35, 0.22, 0.12"/>
		</bsdf>
	</shape>
	<!-- The glass ball on the counter. -->
	<shape type="sphere">
		<point name="center" x="0.5" y="1.05" z="-1.58"/>
		<float name="radius" value="0.15"/>
		<bsdf type="dielectric">
			<string name="int_ior" value="bk7"/>
			<string name="ext_ior" value="air"/>
		</bsdf>
	</shape>
</scene>
