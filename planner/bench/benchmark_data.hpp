#pragma once
// A domain's benchmark data (models/domains/<d>/benchmarks.json): the skeleton the optimiser
// benchmark optimises and the ranges of the random targets every planning benchmark and the planner
// tests draw, so that a new domain brings its own and no code names a domain.

#include <array>
#include <filesystem>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "planner/core/planner.hpp"

namespace lsp::planner::bench {

/// Random targets of the object's full pose that need several skills.
struct TargetRanges {
  /// Uniform ranges of x, y, z (m) and yaw (rad); z unset: resting on the table on the face the flip
  /// put down.
  std::array<double, 2> x_m{}, y_m{}, yaw_rad{};
  std::optional<std::array<double, 2>> z_m;
  /// always: the box ends on a side face (roll or pitch ±pi/2, drawn); never: flat; variant: the
  /// caller's `flipped` decides (flat and flipped targets belong to different skeleton families).
  enum class Flip { always, never, variant } flip = Flip::never;
};

struct BenchmarkData {
  /// Lifted action names whose subgoals `lsp-plan-bench optimizers` optimises.
  std::vector<std::string> optimizers_skeleton;
  TargetRanges targets;
};

/// Reads `<domain_dir>/benchmarks.json`. Throws std::runtime_error naming the file, the field and
/// what was expected.
BenchmarkData load_benchmarks(const std::filesystem::path& domain_dir);

/// A random target from the ranges: five draws per call whatever the domain, so target k of a
/// sequence depends only on the seed and k. The pose not drawn is the domain's initial one; all six
/// object coordinates are scored.
planner::Target random_target(const TargetRanges& ranges, const planner::DomainGeometry& geometry, std::mt19937_64& rng, bool flipped);

}  // namespace lsp::planner::bench
