#include "gadfly/particles/particle_store.hpp"

#include <stdexcept>

namespace gadfly::particles {

void ParticleStore::resize(std::size_t n, std::size_t n_gas) {
  if (n_gas > n) throw std::logic_error("ParticleStore::resize: more gas than particles");
  for_each_column([n](const char*, auto& c) { c.resize(n); });
  for_each_gas_column([n_gas](const char*, auto& c) { c.resize(n_gas); });
}

std::array<std::uint64_t, kNumTypes> ParticleStore::count_by_type() const {
  std::array<std::uint64_t, kNumTypes> n{};
  for (auto t : type) ++n[static_cast<std::size_t>(t)];
  return n;
}

void ParticleStore::permute(const std::vector<std::size_t>& order) {
  const std::size_t ng = n_gas();
  if (order.size() != size()) throw std::logic_error("ParticleStore::permute: wrong order size");
  for (std::size_t k = 0; k < order.size(); ++k)
    if ((k < ng) != (order[k] < ng))
      throw std::logic_error("ParticleStore::permute: order does not keep gas first");
  auto apply = [&order](auto& column, std::size_t n) {
    using Column = std::decay_t<decltype(column)>;
    Column out(n);
    for (std::size_t k = 0; k < n; ++k) out[k] = column[order[k]];
    column.swap(out);
  };
  for_each_column([&](const char*, auto& c) { apply(c, order.size()); });
  for_each_gas_column([&](const char*, auto& c) { apply(c, ng); });
}

void ParticleStore::append(ParticleStore& other) {
  if (other.with_pm != with_pm || other.with_rho_sync != with_rho_sync ||
      other.with_velocity_gradient != with_velocity_gradient)
    throw std::logic_error("ParticleStore::append: the stores hold other column sets");
  // Both stores visit the same columns in the same order: take the other's by position.
  std::vector<const void*> all, gas;
  other.for_each_column([&](const char*, auto& c) { all.push_back(c.data()); });
  other.for_each_gas_column([&](const char*, auto& c) { gas.push_back(c.data()); });
  const std::size_t g1 = n_gas(), g2 = other.n_gas(), n2 = other.size();
  std::size_t k = 0;
  for_each_column([&](const char*, auto& c) {
    using Column = std::decay_t<decltype(c)>;
    const auto* src = static_cast<const typename Column::value_type*>(all[k++]);
    Column out;
    out.reserve(c.size() + n2);
    out.insert(out.end(), c.begin(), c.begin() + g1);
    out.insert(out.end(), src, src + g2);
    out.insert(out.end(), c.begin() + g1, c.end());
    out.insert(out.end(), src + g2, src + n2);
    c.swap(out);
  });
  k = 0;
  for_each_gas_column([&](const char*, auto& c) {
    using Column = std::decay_t<decltype(c)>;
    const auto* src = static_cast<const typename Column::value_type*>(gas[k++]);
    c.insert(c.end(), src, src + g2);
  });
}

}  // namespace gadfly::particles
