#ifndef LOCUS_CORE_LOCUS_SOLVER_CELL_FUSION_H_
#define LOCUS_CORE_LOCUS_SOLVER_CELL_FUSION_H_

// What the images say of one cell, combined newest first under either
// policy (core/README.md: the two parts of a KNOWN estimate's stddev).

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "core/elevation_map.h"
#include "core/locus_solver.h"
#include "core/locus_solver/frame_view.h"

namespace locus::core::solver {

// Combines what the images say about one cell, newest first. KNOWN beats
// OCCLUDED; OCCLUDED keeps the tightest bound.
class CellFusion {
 public:
  // False once the answer cannot change (the newest policy has a KNOWN), or
  // once `settle_views` frames (> 0) have said something of the cell
  // (CountView), or twice as many have had its line in view, whatever they
  // said (CountLook): LocusSolverOptions::settle_views.
  bool WantsMore(MapPolicy policy, int settle_views) const {
    if (settle_views > 0 && (views_ >= settle_views || looks_ >= 2 * settle_views)) return false;
    return policy == MapPolicy::kFused || weight_ == 0.0;
  }

  // A frame said something of the cell (KNOWN or OCCLUDED).
  void CountView() { ++views_; }
  // A frame's valid pixels met the cell's line (CellEvidence::looked),
  // whatever it found there.
  void CountLook() { ++looks_; }

  void Add(const CellEvidence& evidence) {
    if (evidence.label == CellLabel::kOccluded) {
      upper_bound_m_ = std::min(upper_bound_m_, evidence.upper_bound_m);
      return;
    }
    const double noise_variance = evidence.stddev_m * evidence.stddev_m;
    const double variance = noise_variance + evidence.systematic_m * evidence.systematic_m;
    if (weight_ > 0.0) {
      // The newer estimate wins a conflict: an older image that disagrees
      // saw a scene that has changed (a moved leg, a shifted rock).
      const double gate = kFusionGateSigmas * std::sqrt(variance + Variance());
      if (std::abs(evidence.elevation_m - weighted_sum_m_ / weight_) > gate) return;
    }
    const double weight = 1.0 / variance;
    weight_ += weight;
    weighted_sum_m_ += weight * evidence.elevation_m;
    weighted_noise_sq_ += weight * weight * noise_variance;
    weighted_systematic_m_ += weight * evidence.systematic_m;
  }

  void WriteTo(std::size_t index, ElevationMap* map) const {
    if (weight_ > 0.0) {
      map->label[index] = static_cast<uint8_t>(CellLabel::kKnown);
      map->elevation_m[index] = static_cast<float>(weighted_sum_m_ / weight_);
      map->stddev_m[index] = static_cast<float>(std::sqrt(Variance()));
    } else if (std::isfinite(upper_bound_m_)) {
      map->label[index] = static_cast<uint8_t>(CellLabel::kOccluded);
      map->upper_bound_m[index] = static_cast<float>(upper_bound_m_);
    }
  }

 private:
  // The weighted mean's variance. The images' range noise is independent;
  // their fits' model errors are taken as shared (images that fuse see the
  // cell from nearby poses, so their windows bend alike): they add as
  // stddevs, and do not average down with the noise.
  double Variance() const {
    const double systematic_m = weighted_systematic_m_ / weight_;
    return weighted_noise_sq_ / (weight_ * weight_) + systematic_m * systematic_m;
  }

  static constexpr double kFusionGateSigmas = 3.0;
  // Over the images fused, weights w = 1 / (noise^2 + systematic^2):
  double weight_ = 0.0;                 // sum of w
  double weighted_sum_m_ = 0.0;         // sum of w elevation
  double weighted_noise_sq_ = 0.0;      // sum of w^2 noise^2
  double weighted_systematic_m_ = 0.0;  // sum of w systematic
  double upper_bound_m_ = std::numeric_limits<double>::infinity();
  int views_ = 0;  // frames that said something of the cell
  int looks_ = 0;  // frames that had it in view
};

}  // namespace locus::core::solver

#endif  // LOCUS_CORE_LOCUS_SOLVER_CELL_FUSION_H_
