#pragma once
// Grid convergence of the compare metrics over levels h, h/2, h/4 (mpapic converge):
// observed order, Richardson extrapolation and the grid convergence index (Roache 1994;
// Celik et al. 2008, the ASME V&V 20 procedure). Derivation: compare/convergence.md.

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace mpapic::compare {

struct ConvergenceEstimate {
  std::optional<double> order;       // observed order p; null when not monotone or not converging
  std::optional<double> richardson;  // f_exact estimate from the two finest levels and p
  std::optional<double> gci_fine;    // GCI of the finest level, relative (0.01 = 1 %)
  std::string behaviour;             // monotone | oscillatory | diverging | converged | too few levels
};

// `values` from coarse to fine with refinement ratio r (grid spacing h_i = h_0 / r^i); uses
// the three finest. Safety factor 1.25 (three grids). Monotone convergence:
// p = ln((f3 - f2) / (f2 - f1)) / ln r (f1 finest), f_exact = f1 + (f1 - f2) / (r^p - 1),
// GCI = 1.25 |(f1 - f2) / f1| / (r^p - 1).
ConvergenceEstimate grid_convergence(const std::vector<double>& values, double r = 2.0);

// The convergence table of a study: per flat metric present at every level, its values
// and the estimate (metrics.md CONVERGENCE). `levels[i]` is {"cells": [...], "h": ...,
// "metrics": the flat map of that level's metrics.json}, coarse to fine.
nlohmann::json convergence_table(const nlohmann::json& levels, double r = 2.0);

}  // namespace mpapic::compare

namespace mpapic::compare {

// The distance of every test run from the reference per level (metrics.md CONVERGENCE):
// relative L2 errors of velocity and vorticity (whole and bulk) and |test / reference - 1|
// of the bulk kinetic energy and enstrophy; per pair of successive levels the observed
// order log_r(d_coarse / d_fine); "shrinks" when d falls at every refinement.
// `reference` is the reference run's label.
nlohmann::json distance_table(const nlohmann::json& levels, const std::string& reference, double r = 2.0);

}  // namespace mpapic::compare
