#pragma once
// The plan of a paired batch (mpapic pair): which APIC runs, their directory names, and
// the key under which an OpenFOAM reference may be reused.

#include <cstdint>
#include <string>
#include <vector>

#include "data_formats/case_file.hpp"

namespace mpapic {

struct PairRun {
  std::string label;                   // directory under RUN: apic_nut0.01[_theta3]
  std::string nu_t, theta;             // as given on the command line ("" theta: the case's)
  std::vector<std::string> overrides;  // --set strings for this run (after the batch's own)
};

// Run directories: "apic_nut" + nu_t as typed; "_theta" + theta is appended only when
// more than one theta is swept, so the common one-theta batch keeps short names.
// Throws CaseError for a value that is not a number (nu_t >= 0, theta > 0) or a repeat.
std::vector<PairRun> plan_runs(const std::vector<std::string>& nu_t,
                               const std::vector<std::string>& theta);

// What decides the OpenFOAM result: the resolved case without the tables OpenFOAM never
// reads ([micropolar], [apic], [compare], [benchmark]), plus the mesh and rank count.
std::string foam_reference_text(const Case& c, const std::string& mesh, int np);
// 64-bit FNV-1a of that text, as 16 hex digits (a change detector, not a security hash).
std::string foam_reference_key(const Case& c, const std::string& mesh, int np);

}  // namespace mpapic
