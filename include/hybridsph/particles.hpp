// Particle storage: structure of arrays, local particles first and ghosts after them.
//
// Position, velocity, mass, global id and kind are always present. Every other field is
// optional and allocated only when a phase the scene built declares it (an effect the case
// does not name costs no memory). The halo code packs fields generically through FieldSet, so
// a new field needs no new communication code.
#pragma once

#include "hybridsph/vec.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace hybridsph {

enum class Kind : std::uint8_t { Fluid = 0, Wall = 1 };

/// Fields that phases read, write, exchange and output (the snapshot columns and their names:
/// hybridsph/io/fields.hpp).
enum class Field : unsigned {
  Position,      ///< x (core)
  Velocity,      ///< v (core)
  Density,       ///< rho
  Pressure,      ///< p (every method: Tait, PCISPH, gas EOS, or the hybrid's virial)
  Energy,        ///< specific internal energy u (hybrid heat, gas)
  EnergyRate,    ///< du/dt of the current step (gas; integrated with u, local only)
  Acceleration,  ///< a of the current step (local only)
  AccelPrev,     ///< a of the previous step (Newmark displacement)
  Displacement,  ///< predicted displacement dr of the step (hybrid density)
  Clamped,       ///< number of clamped pairs of the particle this step (hybrid)
  Neighbours,    ///< neighbour count
  DivPressure,   ///< pressure of DFSPH's divergence-free solver (its warm start)
  Smoothing,     ///< per-particle support radius H_i (gas with adaptive smoothing lengths)
  Omega,         ///< grad-h correction Omega_i (gas, Springel & Hernquist 2002)
  AvAlpha,       ///< per-particle artificial-viscosity coefficient alpha_i (gas switch)
  DivVelocity,   ///< div v of the last evaluation (gas switch; Cullen & Dehnen's d/dt)
  Count
};

/// Whether a field has one value per particle or D.
constexpr bool is_vector_field(Field f) {
  return f == Field::Position || f == Field::Velocity || f == Field::Acceleration ||
         f == Field::AccelPrev || f == Field::Displacement;
}

class FieldSet {
 public:
  constexpr FieldSet() = default;
  constexpr FieldSet(std::initializer_list<Field> fields) {
    for (Field f : fields) bits_ |= bit(f);
  }
  constexpr bool has(Field f) const { return (bits_ & bit(f)) != 0; }
  constexpr bool empty() const { return bits_ == 0; }
  constexpr FieldSet operator|(FieldSet o) const { return FieldSet(bits_ | o.bits_); }
  constexpr FieldSet operator&(FieldSet o) const { return FieldSet(bits_ & o.bits_); }
  constexpr FieldSet without(FieldSet o) const { return FieldSet(bits_ & ~o.bits_); }
  constexpr FieldSet& operator|=(FieldSet o) {
    bits_ |= o.bits_;
    return *this;
  }
  constexpr bool operator==(const FieldSet&) const = default;
  template <class F>
  void for_each(F&& fn) const {
    for (unsigned k = 0; k < static_cast<unsigned>(Field::Count); ++k)
      if (bits_ & (1u << k)) fn(static_cast<Field>(k));
  }

 private:
  constexpr explicit FieldSet(unsigned bits) : bits_(bits) {}
  static constexpr unsigned bit(Field f) { return 1u << static_cast<unsigned>(f); }
  unsigned bits_ = 0;
};

template <int D>
class Particles {
 public:
  // Core fields, always present.
  std::vector<Vec<D>> x, v;
  std::vector<double> m;
  std::vector<std::int64_t> id;  ///< global id, unique within its kind
  std::vector<Kind> kind;

  // Optional fields: empty unless enabled.
  std::vector<double> rho, p, u, du, clamped, neighbours, p_div;
  std::vector<double> h, omega, alpha, div_v;  ///< gas: support H_i, Omega_i, alpha_i, div v_i
  std::vector<Vec<D>> a, a_prev, dr;

  std::size_t n_local = 0;  ///< particles [0, n_local) are owned; the rest are ghosts

  std::size_t size() const { return x.size(); }
  std::size_t n_ghost() const { return size() - n_local; }
  FieldSet enabled() const { return enabled_; }
  bool has(Field f) const { return enabled_.has(f); }

  /// Allocates the given optional fields (idempotent). New values are zero.
  void enable(FieldSet fields) {
    enabled_ |= fields | FieldSet{Field::Position, Field::Velocity};
    resize(size());
  }

  /// Capacity for n particles in every enabled array, exactly (std::vector's own growth would
  /// double it: up to half of the particle storage would be slack).
  void reserve(std::size_t n) {
    x.reserve(n);
    v.reserve(n);
    m.reserve(n);
    id.reserve(n);
    kind.reserve(n);
    for_each_optional([&](Field f) {
      if (is_vector_field(f))
        vec(f).reserve(n);
      else
        scalar(f).reserve(n);
    });
  }

  /// Bytes the particle arrays hold (capacities).
  std::size_t bytes() const {
    std::size_t b = x.capacity() * sizeof(Vec<D>) + v.capacity() * sizeof(Vec<D>) +
                    m.capacity() * sizeof(double) + id.capacity() * sizeof(std::int64_t) +
                    kind.capacity() * sizeof(Kind);
    optional_fields().for_each([&](Field f) {
      b += is_vector_field(f) ? vec(f).capacity() * sizeof(Vec<D>)
                              : scalar(f).capacity() * sizeof(double);
    });
    return b;
  }

  /// Resizes every enabled array; growing beyond the capacity reserves n + n / 32 (ghosts
  /// and migrants arrive in batches: a little room, never a doubling).
  void resize(std::size_t n) {
    if (n > x.capacity() && n > 64) reserve(n + n / 32);
    x.resize(n, Vec<D>::Zero());
    v.resize(n, Vec<D>::Zero());
    m.resize(n, 0.0);
    id.resize(n, -1);
    kind.resize(n, Kind::Fluid);
    for_each_optional([&](Field f) {
      if (is_vector_field(f))
        vec(f).resize(n, Vec<D>::Zero());
      else
        scalar(f).resize(n, 0.0);
    });
  }

  /// Drops the ghosts.
  void drop_ghosts() { resize(n_local); }

  /// Appends one particle (as a local if no ghost exists yet); returns its index.
  std::size_t push_back(const Vec<D>& xi, const Vec<D>& vi, double mi, std::int64_t idi, Kind k) {
    const std::size_t i = size();
    resize(i + 1);
    x[i] = xi;
    v[i] = vi;
    m[i] = mi;
    id[i] = idi;
    kind[i] = k;
    return i;
  }

  std::vector<double>& scalar(Field f) {
    switch (f) {
      case Field::Density:
        return rho;
      case Field::Pressure:
        return p;
      case Field::Energy:
        return u;
      case Field::EnergyRate:
        return du;
      case Field::Clamped:
        return clamped;
      case Field::Neighbours:
        return neighbours;
      case Field::DivPressure:
        return p_div;
      case Field::Smoothing:
        return h;
      case Field::Omega:
        return omega;
      case Field::AvAlpha:
        return alpha;
      case Field::DivVelocity:
        return div_v;
      default:
        return m;  // unreachable for scalar fields
    }
  }
  const std::vector<double>& scalar(Field f) const {
    return const_cast<Particles*>(this)->scalar(f);
  }
  std::vector<Vec<D>>& vec(Field f) {
    switch (f) {
      case Field::Position:
        return x;
      case Field::Velocity:
        return v;
      case Field::Acceleration:
        return a;
      case Field::AccelPrev:
        return a_prev;
      case Field::Displacement:
        return dr;
      default:
        return x;  // unreachable for vector fields
    }
  }
  const std::vector<Vec<D>>& vec(Field f) const { return const_cast<Particles*>(this)->vec(f); }

  /// Number of doubles a particle occupies when `fields` (plus mass, id, kind) are packed.
  static std::size_t record_size(FieldSet fields) {
    std::size_t n = 3;  // mass, id, kind
    fields.for_each([&](Field f) { n += is_vector_field(f) ? D : 1; });
    return n;
  }

  /// Appends particle i's `fields` (and mass, id, kind) to `out`, its position moved by `shift`.
  void pack(std::size_t i, FieldSet fields, const Vec<D>& shift, std::vector<double>& out) const {
    out.push_back(m[i]);
    out.push_back(static_cast<double>(id[i]));  // exact below 2^53
    out.push_back(static_cast<double>(kind[i]));
    fields.for_each([&](Field f) {
      if (is_vector_field(f)) {
        const Vec<D> value = f == Field::Position ? Vec<D>(x[i] + shift) : vec(f)[i];
        for (int k = 0; k < D; ++k) out.push_back(value[k]);
      } else {
        out.push_back(scalar(f)[i]);
      }
    });
  }

  /// Reads one record written by pack() into particle i; returns the pointer past it.
  const double* unpack(std::size_t i, FieldSet fields, const double* in) {
    m[i] = in[0];
    id[i] = static_cast<std::int64_t>(in[1]);
    kind[i] = static_cast<Kind>(static_cast<int>(in[2]));
    in += 3;
    fields.for_each([&](Field f) {
      if (is_vector_field(f)) {
        for (int k = 0; k < D; ++k) vec(f)[i][k] = in[k];
        in += D;
      } else {
        scalar(f)[i] = *in++;
      }
    });
    return in;
  }

  /// Reorders the locals by `order` (a permutation of [0, n_local)); ghosts are dropped.
  void permute_locals(const std::vector<std::size_t>& order) {
    drop_ghosts();
    auto apply = [&](auto& field) {
      auto copy = field;  // one array's copy at a time, of its exact size
      for (std::size_t k = 0; k < order.size(); ++k) field[k] = copy[order[k]];
    };
    apply(x);
    apply(v);
    apply(m);
    apply(id);
    apply(kind);
    for_each_optional([&](Field f) {
      if (is_vector_field(f))
        apply(vec(f));
      else
        apply(scalar(f));
    });
  }

  /// Removes local particle i by moving the last local into its slot (ghosts must be dropped).
  void erase_local_swap(std::size_t i) {
    const std::size_t last = n_local - 1;
    auto mv = [&](auto& field) { field[i] = field[last]; };
    mv(x);
    mv(v);
    mv(m);
    mv(id);
    mv(kind);
    for_each_optional([&](Field f) {
      if (is_vector_field(f))
        mv(vec(f));
      else
        mv(scalar(f));
    });
    --n_local;
    resize(n_local);
  }

  /// Every enabled optional field (everything but position and velocity).
  FieldSet optional_fields() const {
    return enabled_.without(FieldSet{Field::Position, Field::Velocity});
  }

 private:
  template <class F>
  void for_each_optional(F&& fn) {
    optional_fields().for_each(fn);
  }
  FieldSet enabled_{Field::Position, Field::Velocity};
};

}  // namespace hybridsph
