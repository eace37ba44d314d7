#include "common/core/angle_aware.hpp"

#include <algorithm>
#include <limits>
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

CompressedImportance MakeGroundImportance(const AngleAwareSetup& setup) {
  const VirtualField field(setup.target, setup.altitude_m);
  const Grid2D grid = MakeFieldGrid(setup);
  std::vector<double> psi(static_cast<std::size_t>(grid.size()), 0.0);
  const double weight = static_cast<double>(field.layers());
  for (int iy = 0; iy < field.ny(); ++iy) {
    const int row = grid.RowOf(field.CentreY(iy));
    for (int ix = 0; ix < field.nx(); ++ix) {
      const int col = grid.ColumnOf(field.CentreX(ix));
      if (row < 0 || col < 0) {
        throw std::invalid_argument("the target box reaches outside the drone field");
      }
      psi[grid.Index(col, row)] += weight;
    }
  }
  return CompressedImportance(grid, std::move(psi), field.cell_volume());
}

AngleAwareCoordinatorCore::AngleAwareCoordinatorCore(const AngleAwareSetup& setup,
                                                     std::span<const Vec3> angle_points)
    : setup_(setup),
      grid_(MakeFieldGrid(setup)),
      probe_(VirtualField(setup.target, setup.altitude_m), angle_points),
      patch_radius_(PatchRadius(setup)) {
  if (setup.exact_field) {
    phi_.emplace(VirtualField(setup.target, setup.altitude_m), 1.0f);
  } else {
    psi_.emplace(MakeInitialImportance(setup));
  }
  if (setup.angle_blind) ground_.emplace(MakeGroundImportance(setup));
  j0_ = J();
}

double AngleAwareCoordinatorCore::J() const { return phi_ ? phi_->J() : psi_->J(); }

PsiPatch AngleAwareCoordinatorCore::PatchAround(const Vec2& centre) const {
  const CompressedImportance& control = ground_ ? *ground_ : *psi_;
  return control.Cut(grid_.WindowAround(centre, patch_radius_));
}

void AngleAwareCoordinatorCore::Tick(std::span<const Peer> live, CoordinatorTick* out) {
  const CoverageParams& c = setup_.controller.coverage;
  cameras_.clear();
  for (const Peer& d : live) cameras_.push_back(d.p);
  out->terms.clear();
  out->j_near.clear();
  if (phi_) {
    phi_->Step(live, c, setup_.dt_s, sends_terms() ? &out->terms : nullptr, &out->j_near);
  } else {
    for (const Vec2& p : cameras_) out->j_near.push_back(psi_->SumWithin(p, 2.0 * c.sigma_m));
    psi_->Fold(cameras_, c.sigma_m, c.delta, setup_.dt_s);
  }
  if (ground_) ground_->Fold(cameras_, c.sigma_m, c.delta, setup_.dt_s);
  probe_.Fold(cameras_, c.sigma_m, c.delta, setup_.dt_s);
}

std::vector<double> AngleAwareCoordinatorCore::PsiSnapshot() const {
  if (phi_) return phi_->Compress(grid_);
  return std::vector<double>(psi_->psi().begin(), psi_->psi().end());
}

double AngleAwareCoordinatorCore::Share5dBelow() const {
  if (!phi_) return std::numeric_limits<double>::quiet_NaN();
  return static_cast<double>(phi_->below_count()) / static_cast<double>(phi_->size());
}

AngleAwareAgentCore::AngleAwareAgentCore(const AngleAwareSetup& setup, int id)
    : id_(id), grid_(MakeFieldGrid(setup)), params_(setup.controller) {
  params_.coverage.cell_volume = VirtualField(setup.target, setup.altitude_m).cell_volume();
}

ControlResult AngleAwareAgentCore::Step(const Vec2& p, std::span<const Peer> peers,
                                        std::span<const Vec2> obstacles, const PsiView& psi) {
  return ComputeControl(grid_, psi, id_, p, peers, obstacles, params_, Vec2::Zero(), &scratch_);
}

ControlResult AngleAwareAgentCore::StepWithTerms(const Vec2& p, std::span<const Vec2> obstacles,
                                                 const CoverageTerms& terms) const {
  return SolveControl(terms, p, obstacles, params_, Vec2::Zero());
}

}  // namespace vantage::core
