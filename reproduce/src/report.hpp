// report.hpp — REPORT.md of a reproduction (report.cpp): the paper's
// statistics next to ours, why the ones that disagree do, the runs and the
// figures.
#pragma once

#include <string>
#include <vector>

#include "rubble/reproduce/reproduce.hpp"

namespace rubble::reproduce {

// Writes out_dir/REPORT.md. `realizations`: realization_report()'s section;
// wall_seconds: the whole reproduction's wall time.
void write_report(const ReproductionOptions& opt, const std::vector<CaseResult>& cases,
                  const ChainStudy& chain, const std::vector<Figure>& figs,
                  const std::string& realizations, double wall_seconds, const std::string& out_dir);

}  // namespace rubble::reproduce
