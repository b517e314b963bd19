<?xml version="1.0"?>
<!-- A Mitsuba 3 scene using every element `render` reads (see the README's scene-format section);
     tests/renderer/mitsuba3_scene_test.cpp renders it and expects no warnings.
     render scenes/mitsuba3_features.xml -o features.exr -->
<scene version="3.0.0">
    <default name="spp" value="16"/>
    <default name="max_depth" value="6"/>
    <default name="albedo" value="0.5"/>
    <default name="resx" value="160"/>
    <default name="resy" value="120"/>

    <!-- Meshes, spectra and the included file are found in this folder. -->
    <path value="mitsuba3_features"/>
    <include filename="materials.xml"/>

    <!-- The moment wrapper: our EXRs always carry the second moment. -->
    <integrator type="moment">
        <integrator type="path">
            <integer name="max_depth" value="$max_depth"/>
            <integer name="rr_depth" value="4"/>
            <boolean name="hide_emitters" value="false"/>
        </integrator>
    </integrator>

    <sensor type="perspective">
        <string name="focal_length" value="28mm"/>
        <float name="near_clip" value="0.1"/>
        <float name="far_clip" value="100"/>
        <float name="principal_point_offset_x" value="0"/>
        <float name="principal_point_offset_y" value="0.02"/>
        <transform name="to_world">
            <lookat origin="0, -6.5, 3.5" target="0, 0, 0.6" up="0, 0, 1"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="$resx"/>
            <integer name="height" value="$resy"/>
            <string name="file_format" value="openexr"/>
            <string name="pixel_format" value="rgb"/>
            <string name="component_format" value="float32"/>
            <rfilter type="box"/>
        </film>
    </sensor>

    <!-- Lights: a disk facing down, a point light, a dim sky. -->
    <shape type="disk">
        <transform name="to_world">
            <scale value="0.8"/>
            <rotate value="1, 0, 0" angle="180"/>
            <translate value="-1, 0.5, 4"/>
        </transform>
        <emitter type="area">
            <rgb name="radiance" value="30"/>
        </emitter>
    </shape>
    <emitter type="point">
        <point name="position" x="2.5" y="-2" z="3"/>
        <rgb name="intensity" value="15"/>
    </emitter>
    <emitter type="constant">
        <rgb name="radiance" value="0.05"/>
    </emitter>

    <!-- Floor: a rectangle with a checkerboard, transformed by a 3x3 matrix and a translation. -->
    <shape type="rectangle">
        <transform name="to_world">
            <matrix value="4 0 0  0 4 0  0 0 1"/>
            <translate x="0" y="0" z="0"/>
        </transform>
        <ref id="checks" name="bsdf"/>
    </shape>

    <!-- Analytic shapes. -->
    <shape type="sphere">
        <point name="center" value="1.4, 0.6, 0.6"/>
        <float name="radius" value="0.6"/>
        <ref id="red_plastic"/>
    </shape>
    <shape type="cylinder">
        <point name="p0" value="-2, 1.5, 0"/>
        <point name="p1" value="-2, 1.5, 1.6"/>
        <float name="radius" value="0.35"/>
        <ref id="paper"/>
    </shape>
    <shape type="cube">
        <transform name="to_world">
            <scale value="0.35"/>
            <rotate value="0, 0, 1" angle="30"/>
            <translate value="0.2, -1.2, 0.35"/>
        </transform>
        <ref id="yellow"/>
    </shape>

    <!-- Mesh files: obj (computed smooth normals, flipped texture coordinates), ply with face
         normals, serialized by index; a 16-number matrix. -->
    <shape type="obj">
        <string name="filename" value="tetrahedron.obj"/>
        <boolean name="flip_tex_coords" value="true"/>
        <transform name="to_world">
            <scale value="1.2"/>
            <translate value="-0.9, -0.3, 0"/>
        </transform>
        <ref id="default_grey"/>
    </shape>
    <shape type="ply">
        <string name="filename" value="wedge.ply"/>
        <boolean name="face_normals" value="true"/>
        <transform name="to_world">
            <matrix value="0.8 0 0 1.6  0 0.8 0 -1.8  0 0 0.8 0.01  0 0 0 1"/>
        </transform>
        <ref id="grey"/>
    </shape>
    <shape type="serialized">
        <string name="filename" value="shapes.serialized"/>
        <integer name="shape_index" value="1"/>
        <transform name="to_world">
            <rotate x="1" angle="90"/>
            <translate value="0.6, 2.2, 0"/>
        </transform>
        <ref id="paper"/>
    </shape>

    <!-- A shapegroup of two shapes, instanced twice. -->
    <shape type="shapegroup" id="post">
        <shape type="serialized">
            <string name="filename" value="shapes.serialized"/>
            <transform name="to_world">
                <scale value="0.15"/>
                <translate value="0, 0, 0.01"/>
            </transform>
            <ref id="grey"/>
        </shape>
        <shape type="sphere">
            <point name="center" value="0, 0, 0.3"/>
            <float name="radius" value="0.12"/>
            <ref id="yellow"/>
        </shape>
    </shape>
    <shape type="instance">
        <ref id="post"/>
        <transform name="to_world">
            <translate value="2.6, 1.5, 0"/>
        </transform>
    </shape>
    <shape type="instance">
        <ref id="post"/>
        <transform name="to_world">
            <translate value="-2.6, -1.5, 0"/>
        </transform>
    </shape>
</scene>
