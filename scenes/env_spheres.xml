<?xml version="1.0" encoding="utf-8"?>
<!-- Three spheres under an environment map, for the comparison with Blender Cycles 3.4
     (tools/cycles/env_spheres.py builds the same scene; tools/cycles/compare_scene.sh compares):
     left to right in the picture, a smooth glass sphere (dielectric, IOR 1.5 in air), a GGX-rough
     glass sphere and a GGX-rough mirror (alpha 0.2 each), radius 1, side by side along x, over
     nothing: every path ends in the map. Only models both renderers share. The map is
     textures/env_spheres_sky.exr (tools/cycles/env_spheres_sky.sh): sky, checkered ground, a small
     bright sun behind the camera, a red pole behind the spheres, a green block towards -x.
     Coordinates: y up; the camera looks along +z (the map's u = 1/2), so +x is on the picture's left.
     Parameters: -D resx=160 -D resy=96 -D spp=64 -D depth=12 -D envmap=FILE (lat-long EXR)
     -D alpha=0.2 (both rough spheres). -->
<scene version="3.0.0">
	<default name="resx" value="160"/>
	<default name="resy" value="96"/>
	<default name="spp" value="64"/>
	<default name="depth" value="12"/>
	<default name="envmap" value="textures/env_spheres_sky.exr"/>
	<default name="alpha" value="0.2"/>

	<integrator type="path">
		<integer name="max_depth" value="$depth"/>
	</integrator>

	<sensor type="perspective">
		<float name="fov" value="55"/>
		<string name="fov_axis" value="x"/>
		<transform name="to_world">
			<lookat origin="0, 0.5, -7" target="0, 0, 0" up="0, 1, 0"/>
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

	<emitter type="envmap">
		<string name="filename" value="$envmap"/>
	</emitter>

	<shape type="sphere">
		<point name="center" value="2.2, 0, 0"/>
		<float name="radius" value="1"/>
		<bsdf type="dielectric">
			<float name="int_ior" value="1.5"/>
			<float name="ext_ior" value="1.0"/>
		</bsdf>
	</shape>
	<shape type="sphere">
		<point name="center" value="0, 0, 0"/>
		<float name="radius" value="1"/>
		<bsdf type="roughdielectric">
			<string name="distribution" value="ggx"/>
			<float name="alpha" value="$alpha"/>
			<float name="int_ior" value="1.5"/>
			<float name="ext_ior" value="1.0"/>
		</bsdf>
	</shape>
	<shape type="sphere">
		<point name="center" value="-2.2, 0, 0"/>
		<float name="radius" value="1"/>
		<bsdf type="roughconductor">
			<string name="material" value="none"/>
			<string name="distribution" value="ggx"/>
			<float name="alpha" value="$alpha"/>
		</bsdf>
	</shape>
</scene>
