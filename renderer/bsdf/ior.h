// Mitsuba's named refractive indices (dielectrics: int_ior / ext_ior given by name) and named
// conductors (conductor / roughconductor `material`: complex IOR eta + i k in RGB).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "renderer/math.h"

namespace darkroom {

struct NamedIor {
  const char* name;
  double value;
};
// Mitsuba 3's table (ior.h: Hecht, "Optics", 4th ed., 0-20 degrees C at ~589 nm).
const std::vector<NamedIor>& named_iors();
// The IOR of a name, compared lower-cased as Mitsuba does; nullopt when unknown.
std::optional<double> find_ior(const std::string& name);

struct NamedConductor {
  const char* name;
  Color eta, k;
};
// Every material of Mitsuba 3's data/ior folder, converted as its RGB variants do
// (tools/conductor_rgb.py wrote conductor_table.cpp). "none" is not in it (eta 0, k 1).
const std::vector<NamedConductor>& named_conductors();
// Exact, case-sensitive name (Mitsuba opens the file "<name>.eta.spd"); nullptr when unknown.
const NamedConductor* find_conductor(const std::string& name);

}  // namespace darkroom
