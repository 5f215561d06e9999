/// @file field_registry.hpp  Names each particle field once (DESIGN.md section 5).
///
/// I/O, exchange and restart code iterate over this table instead of naming fields by hand.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "gadfly/particles/particle_store.hpp"

namespace gadfly::particles {

/// Element type of a column as stored in memory.
enum class ElementType { Float64, Float32, UInt64, Int8 };

/// Exponents of the internal units and cosmological factors (GADGET-4 dataset attributes).
struct UnitExponents {
  double length = 0, mass = 0, velocity = 0, a = 0, h = 0;
};

/// Raw view of one column: pointer to the first element, element type and components.
struct ColumnView {
  void* data = nullptr;
  ElementType element = ElementType::Float64;
  int components = 1;
  std::size_t count = 0;  ///< number of particles in the column
};

/// One particle field.
struct FieldInfo {
  std::string name;          ///< HDF5 dataset name (GADGET-4 names where they exist)
  std::string description;   ///< one line, written as the dataset's Description attribute
  bool gas_only = false;     ///< exists for gas (type 0) only
  bool in_ics = false;       ///< read from IC files when present
  bool required_in_ics = false;  ///< an IC file without it is rejected
  bool in_snapshot = false;  ///< written to snapshots
  UnitExponents units;
  std::function<ColumnView(ParticleStore&)> column;  ///< access to the column
};

/// The registry of every field gadfly knows, in output order.
const std::vector<FieldInfo>& field_registry();
/// Look up a field by its HDF5 name (nullptr if unknown).
const FieldInfo* find_field(const std::string& name);

}  // namespace gadfly::particles
