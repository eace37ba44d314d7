#include "common/core/angle_aware.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace vantage::core {

Grid2D MakeFieldGrid(const AngleAwareSetup& setup) {
  return Grid2D(setup.controller.field_x, setup.controller.field_y, setup.field_cell_m,
                setup.field_cell_m);
}

CompressedImportance MakeInitialImportance(const AngleAwareSetup& setup) {
  const VirtualField field(setup.target, setup.altitude_m);
  const Grid2D grid = MakeFieldGrid(setup);
  std::int64_t outside = 0;
  std::vector<double> psi = CompressUniform(field, grid, 1.0, &outside);
  if (outside > 0) {
    std::ostringstream os;
    os << outside << " of the " << field.size()
       << " virtual-field cells are seen from positions zeta(q) outside the drone field; "
          "enlarge the field or shrink the target box or its angle ranges";
    throw std::invalid_argument(os.str());
  }
  return CompressedImportance(grid, std::move(psi), field.cell_volume());
}

double PatchRadius(const AngleAwareSetup& setup) {
  const double step = std::sqrt(2.0) * setup.controller.speed_limit_mps * setup.dt_s;
  return setup.controller.coverage.truncation_radius_m + step * 1.01 + 1e-9;
}

Vec2 StepKinematics(const Vec2& p, const Vec2& u, double speed_limit_mps, double dt_s) {
  Vec2 v = u.allFinite() ? u : Vec2::Zero();
  v.x() = std::clamp(v.x(), -speed_limit_mps, speed_limit_mps);
  v.y() = std::clamp(v.y(), -speed_limit_mps, speed_limit_mps);
  return p + v * dt_s;
}

AngleAwareCoordinatorCore::AngleAwareCoordinatorCore(const AngleAwareSetup& setup)
    : setup_(setup),
      psi_(MakeInitialImportance(setup)),
      j0_(psi_.J()),
      patch_radius_(PatchRadius(setup)) {}

PsiPatch AngleAwareCoordinatorCore::PatchAround(const Vec2& centre) const {
  return psi_.Cut(psi_.grid().WindowAround(centre, patch_radius_));
}

void AngleAwareCoordinatorCore::Fold(std::span<const Vec2> live_cameras) {
  const CoverageParams& c = setup_.controller.coverage;
  psi_.Fold(live_cameras, c.sigma_m, c.delta, setup_.dt_s);
}

double AngleAwareCoordinatorCore::JNear(const Vec2& p) const {
  return psi_.SumWithin(p, 2.0 * setup_.controller.coverage.sigma_m);
}

AngleAwareAgentCore::AngleAwareAgentCore(const AngleAwareSetup& setup, int id)
    : id_(id), grid_(MakeFieldGrid(setup)), params_(setup.controller) {
  params_.coverage.cell_volume = VirtualField(setup.target, setup.altitude_m).cell_volume();
}

ControlResult AngleAwareAgentCore::Step(const Vec2& p, std::span<const Peer> peers,
                                        std::span<const Vec2> obstacles, const PsiView& psi) {
  return ComputeControl(grid_, psi, id_, p, peers, obstacles, params_, Vec2::Zero(), &scratch_);
}

}  // namespace vantage::core
