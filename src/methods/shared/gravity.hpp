// A uniform body force on the fluid (effects.gravity).
#pragma once

#include "hybridsph/phase.hpp"

namespace hybridsph {

/// A uniform body force.
template <int D>
class Gravity : public Phase<D> {
 public:
  explicit Gravity(const Vec<D>& g) : g_(g) {}
  std::string name() const override { return "gravity"; }
  bool wall_neighbours() const override { return false; }
  bool cached_w() const override { return false; }
  bool cached_g() const override { return false; }
  FieldSet fields() const override { return {Field::Acceleration}; }
  void run(StepContext<D>& ctx) override {
    auto& p = ctx.particles;
    for (std::size_t i = 0; i < p.n_local; ++i)
      if (p.kind[i] == Kind::Fluid) p.a[i] += g_;
  }
  const Vec<D>& g() const { return g_; }

 private:
  Vec<D> g_;
};

}  // namespace hybridsph
