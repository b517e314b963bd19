<?xml version="1.0" encoding="utf-8"?>
<!-- Darkroom's own version of Veach's multiple-importance-sampling scene (Veach 1997, fig. 9.2),
     geometry written for Darkroom. Four rough aluminium plates (GGX), smoothest at the back, each
     tilted so that it mirrors the row of lights towards the camera; four spherical lights, radii
     0.03, 0.1, 0.3 and 0.9 with radiances 1800, 162, 18 and 2, so that their powers (pi L 4 pi r^2)
     are equal. What it tests: light sampling alone is noisy where a large light meets a smooth
     plate, BSDF sampling alone where a small light meets a rough plate; the path integrator's MIS
     (power heuristic) must be clean everywhere: sharp small highlights on the back plate, wide
     blurs on the front one. Parameters (defaults 384, 256, -1, Al): -D res=512 -D spp=1024 -D depth=2 (direct light only)
     -D material=none (a perfect reflector: the chart's twin in Cycles has no conductor Fresnel). -->
<scene version="3.0.0">
	<default name="res" value="384"/>
	<default name="spp" value="256"/>
	<default name="depth" value="-1"/>
	<default name="material" value="Al"/>

	<integrator type="path">
		<integer name="max_depth" value="$depth"/>
	</integrator>

	<sensor type="perspective">
		<float name="fov" value="36"/>
		<string name="fov_axis" value="x"/>
		<transform name="to_world">
			<lookat origin="0, 2.8, 14" target="0, 1.0, 0" up="0, 1, 0"/>
		</transform>
		<!-- independent: every low-discrepancy <sampler> type is rendered with our Sobol points
		     but warns; `render --sampler sobol` picks Sobol without a warning. -->
		<sampler type="sobol">
			<integer name="sample_count" value="$spp"/>
		</sampler>
		<film type="hdrfilm">
			<integer name="width" value="$res"/>
			<integer name="height" value="$res"/>
			<rfilter type="box"/>
		</film>
	</sensor>

	<!-- The plates: 8 x 1.4, rotated about x so that each normal halves the angle between the
	     directions to the camera (0, 2.8, 14) and to the middle of the light row (0, 5, -4). -->
	<shape type="rectangle">
		<transform name="to_world">
			<scale x="4" y="0.7" z="1"/>
			<rotate x="1" angle="-62.912"/>
			<translate x="0" y="1.55" z="-1.9"/>
		</transform>
		<bsdf type="roughconductor">
			<string name="material" value="$material"/>
			<string name="distribution" value="ggx"/>
			<float name="alpha" value="0.005"/>
		</bsdf>
	</shape>
	<shape type="rectangle">
		<transform name="to_world">
			<scale x="4" y="0.7" z="1"/>
			<rotate x="1" angle="-71.555"/>
			<translate x="0" y="0.75" z="0.2"/>
		</transform>
		<bsdf type="roughconductor">
			<string name="material" value="$material"/>
			<string name="distribution" value="ggx"/>
			<float name="alpha" value="0.02"/>
		</bsdf>
	</shape>
	<shape type="rectangle">
		<transform name="to_world">
			<scale x="4" y="0.7" z="1"/>
			<rotate x="1" angle="-77.487"/>
			<translate x="0" y="-0.05" z="2.3"/>
		</transform>
		<bsdf type="roughconductor">
			<string name="material" value="$material"/>
			<string name="distribution" value="ggx"/>
			<float name="alpha" value="0.07"/>
		</bsdf>
	</shape>
	<shape type="rectangle">
		<transform name="to_world">
			<scale x="4" y="0.7" z="1"/>
			<rotate x="1" angle="-82.981"/>
			<translate x="0" y="-0.85" z="4.4"/>
		</transform>
		<bsdf type="roughconductor">
			<string name="material" value="$material"/>
			<string name="distribution" value="ggx"/>
			<float name="alpha" value="0.2"/>
		</bsdf>
	</shape>

	<!-- The lights, smallest on the left; equal power -->
	<shape type="sphere">
		<point name="center" x="-3" y="5" z="-4"/>
		<float name="radius" value="0.03"/>
		<emitter type="area">
			<rgb name="radiance" value="1800"/>
		</emitter>
	</shape>
	<shape type="sphere">
		<point name="center" x="-1" y="5" z="-4"/>
		<float name="radius" value="0.1"/>
		<emitter type="area">
			<rgb name="radiance" value="162"/>
		</emitter>
	</shape>
	<shape type="sphere">
		<point name="center" x="1" y="5" z="-4"/>
		<float name="radius" value="0.3"/>
		<emitter type="area">
			<rgb name="radiance" value="18"/>
		</emitter>
	</shape>
	<shape type="sphere">
		<point name="center" x="3" y="5" z="-4"/>
		<float name="radius" value="0.9"/>
		<emitter type="area">
			<rgb name="radiance" value="2"/>
		</emitter>
	</shape>

	<!-- A dim floor and back wall, and a faint ambient light, so that the plates stand out -->
	<shape type="rectangle">
		<transform name="to_world">
			<scale value="30"/>
			<rotate x="1" angle="-90"/>
			<translate y="-2"/>
		</transform>
		<bsdf type="diffuse">
			<rgb name="reflectance" value="0.1"/>
		</bsdf>
	</shape>
	<shape type="rectangle">
		<transform name="to_world">
			<scale value="30"/>
			<translate z="-8"/>
		</transform>
		<bsdf type="diffuse">
			<rgb name="reflectance" value="0.1"/>
		</bsdf>
	</shape>
	<emitter type="constant">
		<rgb name="radiance" value="0.01"/>
	</emitter>
</scene>
