// The operators `tonemap --op` can run, by name, and one entry point that runs any of them.
#pragma once

#include <string_view>
#include <vector>

#include "common/image.h"
#include "tonemap/aces.h"
#include "tonemap/agx.h"
#include "tonemap/drago.h"
#include "tonemap/durand.h"
#include "tonemap/operator.h"
#include "tonemap/pbr_neutral.h"
#include "tonemap/reinhard_global.h"
#include "tonemap/reinhard_local.h"

namespace darkroom {

enum class ToneOperator {
  reinhard,        // Reinhard et al. 2002, global (eqs. 1-4)
  reinhard_local,  // Reinhard et al. 2002, local dodging-and-burning (eqs. 5-9)
  durand,          // Durand & Dorsey 2002, bilateral base/detail decomposition
  drago,           // Drago et al. 2003, adaptive logarithmic mapping
  // Display view transforms: fixed curves of scene-linear input, no key (view_transform.h).
  agx,          // Sobotka's AgX with Blender 4's parameters
  pbr_neutral,  // Khronos PBR Neutral
  aces,         // Hill's fit of the ACES RRT + sRGB ODT
};

// Every operator's parameters; each struct carries its paper's defaults.
struct OperatorSettings {
  ReinhardGlobalParams reinhard;
  ReinhardLocalParams reinhard_local;
  DurandParams durand;
  DragoParams drago;
  AgxParams agx;
  PbrNeutralParams pbr_neutral;
  AcesParams aces;
};

std::string_view to_string(ToneOperator op);
// agx, pbr-neutral, aces: curves of the scene-linear values with no key of their own.
bool is_view_transform(ToneOperator op);
// Every operator, in the order `--op all` runs them.
const std::vector<ToneOperator>& all_operators();
// An operator's name or "all"; throws UserError naming --op otherwise.
std::vector<ToneOperator> parse_operators(std::string_view text);

// Runs `op` on a straight-alpha RGB(A) image in place (see operator.h for the contract): the
// image becomes the display-linear result; returns every parameter used. In place because a
// fresh 16-Mpx float image costs more to fault in than the operators cost to run.
Attributes apply_operator(ToneOperator op, Image& image, const OperatorSettings& settings);

}  // namespace darkroom
