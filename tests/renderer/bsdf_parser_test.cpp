// Reading Mitsuba's BSDFs from scene files: every named conductor and IOR loads, the file's
// version picks torrey's or Mitsuba 3's meaning, and every user error names file and line.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include "common/error.h"
#include "renderer/bsdf/ior.h"
#include "tests/renderer/render_test_util.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

class BsdfParserTest : public TempDirTest {
 protected:
  // A scene of one sphere with this BSDF, in a file of this version.
  std::string scene_text(const std::string& bsdf, const std::string& version) {
    return fmt::format("<scene version=\"{}\">\n<shape type=\"sphere\">\n{}\n</shape>\n</scene>\n",
                       version, bsdf);
  }
  Bsdf load(const std::string& bsdf, const std::string& version = "3.0.0") {
    write_text(path("s.xml"), scene_text(bsdf, version));
    Scene scene = load_scene(path("s.xml"));
    warnings = scene.warnings;
    return scene.bsdfs.at(scene.shapes.at(0).bsdf);
  }
  std::string error_of(const std::string& bsdf, const std::string& version = "3.0.0") {
    write_text(path("s.xml"), scene_text(bsdf, version));
    return load_error(path("s.xml"));
  }
  std::vector<std::string> warnings;
};

TEST_F(BsdfParserTest, EveryNamedConductorLoads) {
  for (const NamedConductor& c : named_conductors())
    for (const char* type : {"conductor", "roughconductor"}) {
      Bsdf b = load(fmt::format("<bsdf type=\"{}\"><string name=\"material\" value=\"{}\"/></bsdf>",
                                type, c.name));
      Color eta, k;
      if (const auto* m = std::get_if<ConductorBsdf>(&b.model)) {
        eta = m->eta;
        k = m->k;
      } else {
        const auto& r = std::get<RoughConductorBsdf>(b.model);
        eta = r.eta;
        k = r.k;
      }
      EXPECT_EQ(eta, c.eta) << c.name;
      EXPECT_EQ(k, c.k) << c.name;
    }
  // "none" and Mitsuba 3's default: the ideal mirror.
  for (const char* bsdf : {"<bsdf type=\"conductor\"/>",
                           "<bsdf type=\"conductor\"><string name=\"material\" value=\"none\"/></bsdf>"}) {
    Bsdf m_bsdf = load(bsdf);
  const auto& m = std::get<ConductorBsdf>(m_bsdf.model);
    EXPECT_EQ(m.eta, Color(0));
    EXPECT_EQ(m.k, Color(1));
  }
  // Explicit eta and k.
  Bsdf m_bsdf = load("<bsdf type=\"conductor\"><rgb name=\"eta\" value=\"0.2, 0.9, 1.1\"/>"
           "<rgb name=\"k\" value=\"3.9, 2.4, 2.1\"/></bsdf>");
  const auto& m = std::get<ConductorBsdf>(m_bsdf.model);
  EXPECT_EQ(m.eta, Color(0.2f, 0.9f, 1.1f));
  EXPECT_EQ(m.k, Color(3.9f, 2.4f, 2.1f));
}

TEST_F(BsdfParserTest, ConductorDefaultsFollowTheVersion) {
  // Mitsuba 0.6: copper by default, eta and k relative to the outside (air).
  Bsdf copper_bsdf = load("<bsdf type=\"conductor\"/>", "0.6.0");
  const auto& copper = std::get<ConductorBsdf>(copper_bsdf.model);
  const NamedConductor* cu = find_conductor("Cu");
  EXPECT_NEAR(copper.eta.y, cu->eta.y / 1.000277f, 1e-6f);
  EXPECT_NEAR(copper.k.x, cu->k.x / 1.000277f, 1e-6f);
  for (const std::string& w : warnings)
    if (w.find("no <sensor>") == std::string::npos) ADD_FAILURE() << w;
  // Mitsuba 3 refuses a material together with eta / k.
  std::string e = error_of(
      "<bsdf type=\"conductor\"><string name=\"material\" value=\"Au\"/>"
      "<rgb name=\"eta\" value=\"1\"/></bsdf>");
  EXPECT_NE(e.find("s.xml:3: give either 'material' or 'eta' and 'k'"), std::string::npos) << e;
  e = error_of("<bsdf type=\"conductor\">\n<string name=\"material\" value=\"Gold\"/></bsdf>");
  EXPECT_NE(e.find("s.xml:4: unknown conductor material 'Gold'"), std::string::npos) << e;
  EXPECT_NE(e.find("Au"), std::string::npos) << e;
}

TEST_F(BsdfParserTest, EveryNamedIorLoads) {
  for (const NamedIor& ior : named_iors()) {
    Bsdf b = load(fmt::format(
        "<bsdf type=\"dielectric\"><string name=\"int_ior\" value=\"{}\"/>"
        "<string name=\"ext_ior\" value=\"vacuum\"/></bsdf>",
        ior.name));
    EXPECT_FLOAT_EQ(std::get<DielectricBsdf>(b.model).eta, float(ior.value)) << ior.name;
  }
  // Defaults bk7 / air; numbers; 0.6 spellings.
  EXPECT_FLOAT_EQ(std::get<DielectricBsdf>(load("<bsdf type=\"dielectric\"/>").model).eta,
                  float(1.5046 / 1.000277));
  EXPECT_FLOAT_EQ(std::get<ThinDielectricBsdf>(
                      load("<bsdf type=\"thindielectric\"><float name=\"intIOR\" value=\"1.6\"/>"
                           "<float name=\"extIOR\" value=\"1.2\"/></bsdf>",
                           "0.6.0")
                          .model)
                      .eta,
                  float(1.6 / 1.2));
  std::string e = error_of("<bsdf type=\"dielectric\">\n<string name=\"int_ior\" value=\"glass\"/></bsdf>");
  EXPECT_NE(e.find("s.xml:4: 'int_ior': unknown index of refraction 'glass'"), std::string::npos)
      << e;
  EXPECT_NE(e.find("acrylic glass"), std::string::npos) << e;
}

TEST_F(BsdfParserTest, PlasticAndMirrorFollowTheDialect) {
  // torrey's plastic (a 0.6 file bearing torrey's mark: `reflectance`) keeps Schlick's Fresnel;
  // Mitsuba's (3, and 0.6 without torrey's marks: legacy_dialect_test.cpp) is the exact model.
  EXPECT_TRUE(std::holds_alternative<PlasticBsdf>(
      load("<bsdf type=\"plastic\"><rgb name=\"reflectance\" value=\"0.5\"/></bsdf>", "0.6.0").model));
  EXPECT_TRUE(
      std::holds_alternative<MitsubaPlasticBsdf>(load("<bsdf type=\"plastic\"/>", "0.6.0").model));
  Bsdf p_bsdf = load("<bsdf type=\"plastic\"><boolean name=\"nonlinear\" value=\"true\"/>"
           "<string name=\"int_ior\" value=\"bk7\"/></bsdf>");
  const auto& p = std::get<MitsubaPlasticBsdf>(p_bsdf.model);
  EXPECT_TRUE(p.nonlinear);
  EXPECT_FLOAT_EQ(p.eta, float(1.5046 / 1.000277));
  EXPECT_GT(p.fdr_internal, 0.5f);
  EXPECT_TRUE(std::holds_alternative<MirrorBsdf>(load("<bsdf type=\"mirror\"/>", "0.6.0").model));
  EXPECT_NE(error_of("<bsdf type=\"mirror\"/>").find("s.xml:3: bsdf 'mirror' is torrey's"),
            std::string::npos);
}

TEST_F(BsdfParserTest, RoughnessParameters) {
  Bsdf iso_bsdf = load("<bsdf type=\"roughdielectric\"/>");
  const auto& iso = std::get<RoughDielectricBsdf>(iso_bsdf.model);
  EXPECT_EQ(iso.roughness.type, MicrofacetType::Beckmann);  // Mitsuba's defaults
  EXPECT_FLOAT_EQ(microfacet_at(iso.roughness, V2f(0)).alpha_u, 0.1f);
  Bsdf aniso_bsdf = load("<bsdf type=\"roughconductor\"><string name=\"distribution\" value=\"GGX\"/>"
           "<float name=\"alpha_u\" value=\"0.05\"/><float name=\"alpha_v\" value=\"0.3\"/></bsdf>");
  const auto& aniso = std::get<RoughConductorBsdf>(aniso_bsdf.model);
  Microfacet d = microfacet_at(aniso.roughness, V2f(0));
  EXPECT_EQ(d.type, MicrofacetType::Ggx);
  EXPECT_FLOAT_EQ(d.alpha_u, 0.05f);
  EXPECT_FLOAT_EQ(d.alpha_v, 0.3f);
  // alpha as a texture (a checkerboard here).
  Bsdf textured_bsdf = load("<bsdf type=\"roughconductor\"><texture type=\"checkerboard\" name=\"alpha\">"
           "<rgb name=\"color0\" value=\"0.1\"/><rgb name=\"color1\" value=\"0.4\"/></texture></bsdf>");
  const auto& textured = std::get<RoughConductorBsdf>(textured_bsdf.model);
  // A roughness is a scalar lookup: Mitsuba 3's eval_1 gives color1 where eval gives color0.
  EXPECT_NEAR(microfacet_at(textured.roughness, V2f(0.25f, 0.25f)).alpha_u, 0.4f, 1e-5f);
  EXPECT_NEAR(microfacet_at(textured.roughness, V2f(0.75f, 0.25f)).alpha_u, 0.1f, 1e-5f);
  EXPECT_TRUE(std::holds_alternative<CheckerboardTexture>(textured.roughness.alpha_u));
  Bsdf rp_bsdf = load("<bsdf type=\"roughplastic\"><float name=\"alpha\" value=\"0.3\"/></bsdf>");
  const auto& rp = std::get<RoughPlasticBsdf>(rp_bsdf.model);
  EXPECT_FLOAT_EQ(rp.distribution.alpha_u, 0.3f);
  ASSERT_TRUE(rp.external_transmittance);
  EXPECT_GT(rp.external_transmittance->back(), 0.9f);  // (1 - F) at normal incidence ~ 0.96
  // Errors, each naming the line.
  EXPECT_NE(error_of("<bsdf type=\"roughconductor\"><float name=\"alpha_u\" value=\"0.1\"/></bsdf>")
                .find("s.xml:3: both 'alpha_u' and 'alpha_v' must be given"),
            std::string::npos);
  EXPECT_NE(error_of("<bsdf type=\"roughdielectric\">\n<string name=\"distribution\" value=\"phong\"/></bsdf>")
                .find("s.xml:4: microfacet distribution 'phong' is not supported"),
            std::string::npos);
  EXPECT_NE(error_of("<bsdf type=\"roughplastic\"><float name=\"alpha_u\" value=\"0.1\"/>"
                     "<float name=\"alpha_v\" value=\"0.2\"/></bsdf>")
                .find("s.xml:3: roughplastic is isotropic"),
            std::string::npos);
  load("<bsdf type=\"roughconductor\"><boolean name=\"sample_visible\" value=\"false\"/></bsdf>");
  ASSERT_FALSE(warnings.empty());
  EXPECT_NE(warnings[0].find("s.xml:3: sample_visible=false"), std::string::npos) << warnings[0];
}

TEST_F(BsdfParserTest, WrappersTwosidedAndMask) {
  Bsdf b = load("<bsdf type=\"mask\"><bsdf type=\"twosided\"><bsdf type=\"diffuse\"/></bsdf></bsdf>");
  EXPECT_TRUE(b.two_sided);
  ASSERT_TRUE(b.opacity);
  EXPECT_EQ(texture_mean(*b.opacity), Color(0.5f));  // Mitsuba's default opacity
  b = load("<bsdf type=\"twosided\"><bsdf type=\"mask\"><float name=\"opacity\" value=\"0.2\"/>"
           "<bsdf type=\"roughconductor\"/></bsdf></bsdf>");
  EXPECT_TRUE(b.two_sided);
  EXPECT_EQ(texture_mean(*b.opacity), Color(0.2f));
  EXPECT_TRUE(std::holds_alternative<RoughConductorBsdf>(b.model));
  // Dielectrics are two-sided by nature: Mitsuba 3 refuses them in twosided, so do we.
  std::string e = error_of("<bsdf type=\"twosided\"><bsdf type=\"dielectric\"/></bsdf>");
  EXPECT_NE(e.find("s.xml:3: twosided cannot wrap 'dielectric'"), std::string::npos) << e;
}

// Mitsuba 3's checkerboard gives a scalar lookup (roughness, opacity) color0 where a colour
// lookup gives color1: in Mitsuba 3 files the scalar uses get the colours swapped, in 0.6 files
// and colour uses they stay.
TEST_F(BsdfParserTest, CheckerboardAsAScalarSwapsItsColoursInMitsuba3Files) {
  const std::string checks =
      "<texture type=\"checkerboard\" name=\"{}\"><float name=\"color0\" value=\"0.05\"/>"
      "<float name=\"color1\" value=\"0.3\"/></texture>";
  auto colours = [](const Texture& t) {
    const auto& c = std::get<CheckerboardTexture>(t);
    return std::make_pair(c.color0.x, c.color1.x);
  };
  Bsdf b = load("<bsdf type=\"roughconductor\">" + fmt::format(fmt::runtime(checks), "alpha_u") +
                fmt::format(fmt::runtime(checks), "alpha_v") + "</bsdf>");
  const auto& rough = std::get<RoughConductorBsdf>(b.model).roughness;
  EXPECT_EQ(colours(rough.alpha_u), std::make_pair(0.3f, 0.05f));
  EXPECT_EQ(colours(rough.alpha_v), std::make_pair(0.3f, 0.05f));
  EXPECT_TRUE(rough.anisotropic);
  b = load("<bsdf type=\"mask\">" + fmt::format(fmt::runtime(checks), "opacity") +
           "<bsdf type=\"diffuse\">" + fmt::format(fmt::runtime(checks), "reflectance") +
           "</bsdf></bsdf>");
  EXPECT_EQ(colours(*b.opacity), std::make_pair(0.3f, 0.05f));
  EXPECT_EQ(colours(std::get<DiffuseBsdf>(b.model).reflectance), std::make_pair(0.05f, 0.3f));
  b = load("<bsdf type=\"roughconductor\">" + fmt::format(fmt::runtime(checks), "alpha") +
               "</bsdf>",
           "0.6.0");
  EXPECT_EQ(colours(std::get<RoughConductorBsdf>(b.model).roughness.alpha_u),
            std::make_pair(0.05f, 0.3f));
  EXPECT_FALSE(std::get<RoughConductorBsdf>(b.model).roughness.anisotropic);
}

}  // namespace
}  // namespace darkroom::testing
