#include "tonemap/tone_operators.h"

#include <string>

#include "common/error.h"

namespace darkroom {

std::string_view to_string(ToneOperator op) {
  switch (op) {
    case ToneOperator::reinhard: return "reinhard";
    case ToneOperator::reinhard_local: return "reinhard-local";
    case ToneOperator::durand: return "durand";
    case ToneOperator::drago: return "drago";
    case ToneOperator::agx: return "agx";
    case ToneOperator::pbr_neutral: return "pbr-neutral";
    case ToneOperator::aces: return "aces";
  }
  return "?";
}

bool is_view_transform(ToneOperator op) {
  return op == ToneOperator::agx || op == ToneOperator::pbr_neutral || op == ToneOperator::aces;
}

const std::vector<ToneOperator>& all_operators() {
  static const std::vector<ToneOperator> all = {ToneOperator::reinhard, ToneOperator::reinhard_local,
                                                 ToneOperator::durand,   ToneOperator::drago,
                                                 ToneOperator::agx,      ToneOperator::pbr_neutral,
                                                 ToneOperator::aces};
  return all;
}

std::vector<ToneOperator> parse_operators(std::string_view text) {
  if (text == "all") return all_operators();
  for (ToneOperator op : all_operators())
    if (text == to_string(op)) return {op};
  std::string names;
  for (ToneOperator op : all_operators()) names += std::string(to_string(op)) + ", ";
  fail("--op: unknown operator '{}' ({}or all)", text, names);
}

Attributes apply_operator(ToneOperator op, Image& image, const OperatorSettings& settings) {
  switch (op) {
    case ToneOperator::reinhard: return reinhard_global(image, settings.reinhard, image);
    case ToneOperator::durand: return durand(image, settings.durand, image);
    case ToneOperator::drago: return drago(image, settings.drago, image);
    case ToneOperator::agx: return agx(image, settings.agx, image);
    case ToneOperator::pbr_neutral: return pbr_neutral(image, settings.pbr_neutral, image);
    case ToneOperator::aces: return aces(image, settings.aces, image);
    case ToneOperator::reinhard_local: {  // result form only: its blur planes are separate anyway
      ToneMapped mapped = reinhard_local(image, settings.reinhard_local);
      image = std::move(mapped.image);
      return std::move(mapped.parameters);
    }
  }
  fail("internal: operator {} has no implementation", int(op));
}

}  // namespace darkroom
