<?xml version="1.0"?>
<!-- Included by ../mitsuba3_features.xml through its <path>: the scene's materials. -->
<scene version="3.0.0">
    <bsdf type="diffuse" id="grey">
        <rgb name="reflectance" value="$albedo"/>
    </bsdf>
    <bsdf type="twosided" id="paper">
        <bsdf type="diffuse">
            <spectrum name="reflectance" filename="flat.spd"/>
        </bsdf>
    </bsdf>
    <bsdf type="diffuse" id="checks">
        <texture type="checkerboard" name="reflectance">
            <rgb name="color0" value="0.2, 0.25, 0.3"/>
            <rgb name="color1" value="0.8"/>
        </texture>
    </bsdf>
    <bsdf type="plastic" id="red_plastic">
        <rgb name="diffuse_reflectance" value="0.6, 0.1, 0.1"/>
        <float name="int_ior" value="1.5"/>
        <float name="ext_ior" value="1.0"/>
    </bsdf>
    <bsdf type="diffuse" id="yellow">
        <spectrum name="reflectance" value="400:0.1, 500:0.6, 600:0.8, 700:0.8"/>
    </bsdf>
    <alias id="grey" as="default_grey"/>
</scene>
