<?xml version="1.0" encoding="utf-8"?>
<!-- The Cornell box from the published measurements (Cornell University Program of Computer
     Graphics, "Cornell Box Data": geometry in mm, camera at (278, 273, -800), focal length 35 mm
     on a 25 mm film, i.e. a 39.3077 degree field of view). Reflectances are the usual RGB fits of
     the measured spectra; the light's emission is a spectrum (converted through CIE 1931).
     Russian roulette from vertex $rr on (rrDepth; 5 = Mitsuba's default). -D rr=3, which
     tools/chart_render.sh passes (Cycles, as our Cycles scripts set it, roulettes from the first
     bounce): at depth 8 the same RMSE takes 16-17% less time at 8-32 spp, 5-10% less at 128-256;
     it changes noise, not the mean (on env_spheres.xml's glass, early roulette costs more than it
     saves). Parameters: -D res=512 -D spp=1024 -D depth=-1 -D rr=3. -->
<scene version="0.6.0">
	<default name="res" value="256"/>
	<default name="spp" value="64"/>
	<default name="depth" value="-1"/>
	<default name="rr" value="5"/>

	<integrator type="path">
		<integer name="maxDepth" value="$depth"/>
		<integer name="rrDepth" value="$rr"/>
	</integrator>

	<sensor type="perspective">
		<string name="fovAxis" value="y"/>
		<float name="fov" value="39.3077"/>
		<transform name="toWorld">
			<lookAt origin="278, 273, -800" target="278, 273, -799" up="0, 1, 0"/>
		</transform>
		<sampler type="independent">
			<integer name="sampleCount" value="$spp"/>
		</sampler>
		<film type="hdrfilm">
			<integer name="width" value="$res"/>
			<integer name="height" value="$res"/>
			<rfilter type="box"/>
		</film>
	</sensor>

	<bsdf type="diffuse" id="white">
		<rgb name="reflectance" value="0.725, 0.71, 0.68"/>
	</bsdf>
	<bsdf type="diffuse" id="red">
		<rgb name="reflectance" value="0.63, 0.065, 0.05"/>
	</bsdf>
	<bsdf type="diffuse" id="green">
		<rgb name="reflectance" value="0.14, 0.45, 0.091"/>
	</bsdf>

	<shape type="obj">
		<string name="filename" value="cornell_box/light.obj"/>
		<bsdf type="diffuse">
			<rgb name="reflectance" value="0.78"/>
		</bsdf>
		<emitter type="area">
			<spectrum name="radiance" value="400:0, 500:8, 600:15.6, 700:18.4"/>
		</emitter>
	</shape>

	<shape type="obj">
		<string name="filename" value="cornell_box/floor.obj"/>
		<ref id="white"/>
	</shape>
	<shape type="obj">
		<string name="filename" value="cornell_box/ceiling.obj"/>
		<ref id="white"/>
	</shape>
	<shape type="obj">
		<string name="filename" value="cornell_box/back_wall.obj"/>
		<ref id="white"/>
	</shape>
	<shape type="obj">
		<string name="filename" value="cornell_box/red_wall.obj"/>
		<ref id="red"/>
	</shape>
	<shape type="obj">
		<string name="filename" value="cornell_box/green_wall.obj"/>
		<ref id="green"/>
	</shape>
	<shape type="obj">
		<string name="filename" value="cornell_box/short_block.obj"/>
		<ref id="white"/>
	</shape>
	<shape type="obj">
		<string name="filename" value="cornell_box/tall_block.obj"/>
		<ref id="white"/>
	</shape>
</scene>
