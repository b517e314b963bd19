<?xml version="1.0" encoding="utf-8"?>
<!-- A directional sun over a diffuse floor, with a cube casting a shadow: the comparison with
     Blender Cycles 3.4 (tools/cycles/sun_floor.py builds the same scene; tools/cycles/
     compare_scene.sh compares). The sun's irradiance E = (4, 3, 2) W/m^2 arrives along
     (-1, -2, -1)/sqrt(6), at cos(theta) = 2/sqrt(6) to the floor's normal, so the floor's
     radiance where it sees the sun is exactly rho/pi E cos(theta) = (0.519798, 0.389848, 0.259899)
     in direct light (depth 2), plus a little light from the cube at greater depths. Background
     black. Coordinates: y up; the floor is y = 0, 40 x 40 m; the cube is 1 m, on the floor at
     the origin. Parameters: -D resx=160 -D resy=96 -D spp=16 -D depth=8. -->
<scene version="3.0.0">
	<default name="resx" value="160"/>
	<default name="resy" value="96"/>
	<default name="spp" value="16"/>
	<default name="depth" value="8"/>

	<integrator type="path">
		<integer name="max_depth" value="$depth"/>
	</integrator>

	<sensor type="perspective">
		<float name="fov" value="45"/>
		<string name="fov_axis" value="x"/>
		<transform name="to_world">
			<lookat origin="3, 5, -7" target="0, 0, 0.5" up="0, 1, 0"/>
		</transform>
		<sampler type="independent">
			<integer name="sample_count" value="$spp"/>
		</sampler>
		<film type="hdrfilm">
			<integer name="width" value="$resx"/>
			<integer name="height" value="$resy"/>
			<rfilter type="box"/>
		</film>
	</sensor>

	<emitter type="directional">
		<vector name="direction" x="-1" y="-2" z="-1"/>
		<rgb name="irradiance" value="4, 3, 2"/>
	</emitter>

	<shape type="rectangle">
		<transform name="to_world">
			<scale value="20"/>
			<rotate x="1" angle="-90"/>
		</transform>
		<bsdf type="diffuse">
			<rgb name="reflectance" value="0.5"/>
		</bsdf>
	</shape>
	<shape type="cube">
		<transform name="to_world">
			<scale value="0.5"/>
			<translate y="0.5"/>
		</transform>
		<bsdf type="diffuse">
			<rgb name="reflectance" value="0.7, 0.35, 0.2"/>
		</bsdf>
	</shape>
</scene>
