// SPDX-License-Identifier: Apache-2.0
#include "tools/vkterrain/classify_flags.h"

#include <stdexcept>
#include <variant>

namespace vkt::cli {

void add_classify_flags(CLI::App* app, mrf::ClassifyValues& values) {
  for (const mrf::ClassifyOption& o : mrf::classify_options()) {
    CLI::Option* opt =
        std::visit([&](auto m) { return app->add_option(o.flag(), values.*m, o.help); }, o.field);
    opt->capture_default_str();
    if (!o.choices.empty())
      opt->check(CLI::IsMember(o.choices));
    else if (!o.is_text())
      opt->check(CLI::Validator([&o](std::string& s) { return o.error(s); }, o.allowed()));
  }
}

mrf::ClassifierOptions classify_flag_options(const CLI::App* app, mrf::ClassifyValues values,
                                             const grid::ClassModel& model) {
  for (const mrf::ClassifyOption& o : mrf::classify_options())
    if (o.schedule && app->count(o.flag()) > 0) values.model_schedule = false;
  try {
    return mrf::classifier_options(values, model);
  } catch (const std::invalid_argument& e) {  // "<name>: <why>": named by its flag here
    const std::string what = e.what();
    const size_t colon = what.find(": ");
    const mrf::ClassifyOption* o = mrf::find_classify_option(what.substr(0, colon));
    throw CLI::ValidationError(o ? o->flag() + what.substr(colon) : what);
  }
}

}  // namespace vkt::cli
