// SPDX-License-Identifier: Apache-2.0
// Pipeline A's classify options as command-line flags, made from the one table
// (host/mrf/classify_options.h): `vkterrain classify` and `vkterrain bench scans` take the same
// flags, with the same defaults, ranges and help.
#pragma once
#include <CLI/CLI.hpp>

#include "host/grid/class_model.h"
#include "host/mrf/classify_options.h"

namespace vkt::cli {

// One flag per option, bound to its field of `values` (which holds the defaults), each checked
// as it is parsed (a bad value: exit 2, naming the flag).
void add_classify_flags(CLI::App* app, mrf::ClassifyValues& values);

// After parsing: the values with model_schedule cleared when a schedule flag was given, turned
// into the classifier's options (a combination the table cannot refuse alone, such as a cell
// larger than the grid, throws CLI::ValidationError: exit 2).
mrf::ClassifierOptions classify_flag_options(const CLI::App* app, mrf::ClassifyValues values,
                                             const grid::ClassModel& model);

}  // namespace vkt::cli
