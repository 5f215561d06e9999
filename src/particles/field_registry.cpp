#include "gadfly/particles/field_registry.hpp"

#include <type_traits>

namespace gadfly::particles {
namespace {

template <class T>
constexpr ElementType element_of() {
  if constexpr (std::is_same_v<T, double>)
    return ElementType::Float64;
  else if constexpr (std::is_same_v<T, float>)
    return ElementType::Float32;
  else if constexpr (std::is_same_v<T, std::uint64_t>)
    return ElementType::UInt64;
  else if constexpr (std::is_same_v<T, std::int8_t>)
    return ElementType::Int8;
  else
    static_assert(sizeof(T) == 0, "unsupported column element");
}

template <class T>
ColumnView view_of(std::vector<T>& c) {
  return {c.data(), element_of<T>(), 1, c.size()};
}
template <class T>
ColumnView view_of(std::vector<std::array<T, 3>>& c) {
  return {c.data(), element_of<T>(), 3, c.size()};
}

// Unit exponents follow GADGET-4's dataset attributes (formats.md 1.4).
std::vector<FieldInfo> make_registry() {
  std::vector<FieldInfo> r;
  auto add = [&r](std::string name, std::string desc, bool gas_only, bool in_ics, bool required,
                  bool in_snap, UnitExponents u, auto member) {
    FieldInfo f;
    f.name = std::move(name);
    f.description = std::move(desc);
    f.gas_only = gas_only;
    f.in_ics = in_ics;
    f.required_in_ics = required;
    f.in_snapshot = in_snap;
    f.units = u;
    f.column = [member](ParticleStore& p) { return view_of(p.*member); };
    r.push_back(std::move(f));
  };
  add("Coordinates", "Comoving position", false, true, true, true, {1, 0, 0, 1, -1},
      &ParticleStore::pos);
  add("Velocities", "Velocity (GADGET convention u = v_pec / sqrt(a) in comoving runs)", false,
      true, true, true, {0, 0, 1, 0.5, 0}, &ParticleStore::vel);
  add("ParticleIDs", "Unique particle ID", false, true, true, true, {}, &ParticleStore::id);
  add("Masses", "Particle mass", false, true, false, true, {0, 1, 0, 0, -1}, &ParticleStore::mass);
  add("InternalEnergy", "Specific internal energy (physical)", true, true, true, true,
      {0, 0, 2, 0, 0}, &ParticleStore::u);
  add("SmoothingLength", "Kernel support radius H (comoving)", true, true, false, true,
      {1, 0, 0, 1, -1}, &ParticleStore::hsml);
  add("Density", "Comoving kernel density estimate", true, false, false, true, {-3, 1, 0, -3, 2},
      &ParticleStore::rho);
  add("VelocityDivergence", "Kernel estimate of div v", true, false, false, true, {-1, 0, 1, 0, 1},
      &ParticleStore::div_v);
  add("VelocityCurl", "Kernel estimate of curl v", true, false, false, true, {-1, 0, 1, 0, 1},
      &ParticleStore::curl_v);
  add("NumberOfNeighbours", "Effective neighbour number N_i = V_D H^D sum_j W_ij", true, false,
      false, true, {}, &ParticleStore::num_ngb);
  add("Pressure", "Pressure", true, false, false, true, {-1, 1, 2, -3, 2},
      &ParticleStore::pressure);
  add("ArtificialViscosityParameter", "SPH viscosity alpha", true, false, false, true, {},
      &ParticleStore::alpha);
  add("HydroAcceleration", "Hydrodynamic acceleration of the last force evaluation", true, false,
      false, true, {-1, 0, 2, 0, 1}, &ParticleStore::acc_hydro);
  // Optional (OutputPotential, OutputAcceleration; GADGET-4's dataset names). Acceleration is
  // the gravitational part (GADGET-4 writes the total): with HydroAcceleration, both parts can
  // be checked from outside.
  add("Potential", "Gravitational potential of the last force evaluation (no self term)", false,
      false, false, false, {0, 0, 2, 0, 0}, &ParticleStore::potential);
  add("Acceleration", "Gravitational acceleration of the last force evaluation", false, false,
      false, false, {-1, 0, 2, 0, 1}, &ParticleStore::acc_grav);
  return r;
}

}  // namespace

const std::vector<FieldInfo>& field_registry() {
  static const std::vector<FieldInfo> registry = make_registry();
  return registry;
}

const FieldInfo* find_field(const std::string& name) {
  for (const auto& f : field_registry())
    if (f.name == name) return &f;
  return nullptr;
}

}  // namespace gadfly::particles
