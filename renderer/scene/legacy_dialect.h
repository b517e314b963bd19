// Which models a scene file of version below 2 (or without a version) means: torrey's (the
// UCSD teaching renderer's 0.6 dialect) or Mitsuba 0.5/0.6's. They differ in `plastic`
// (torrey's: Schlick's Fresnel, no internal scattering) and `phong` (torrey's: one lobe of
// `reflectance`; Mitsuba's: diffuse + specular). The rule (Auto): torrey's when the scene has
// one of torrey's marks, else Mitsuba's. torrey's marks are what Mitsuba 0.x does not have: the
// <background> element; the BSDFs mirror, blinn, blinnphong, blinn_phong, blinn_microfacet,
// blinnphong_microfacet; a plastic or phong with a `reflectance`. --dialect overrides the rule.
#pragma once

#include <string>

#include "renderer/scene/xml_document.h"

namespace darkroom {

enum class LegacyDialect {
  Auto,     // by the scene's marks (the rule above)
  Torrey,   // torrey's models in every 0.x file of the scene
  Mitsuba,  // Mitsuba 0.5/0.6's models in every 0.x file of the scene
};

struct DialectChoice {
  bool has_legacy_files = false;  // any object read from a 0.x file
  bool torrey = false;            // those objects are read as torrey's
  std::string reason;             // "file:line: <background>" or the like: why (empty: no mark)
  bool overridden = false;        // --dialect chose otherwise than the rule would
};

// Decides and marks every object of a 0.x file (SceneObject::torrey).
DialectChoice apply_legacy_dialect(XmlScene& scene, LegacyDialect dialect);

}  // namespace darkroom
