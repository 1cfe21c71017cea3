// SPDX-License-Identifier: Apache-2.0
// `vkterrain classifier fit/predict` and `vkterrain update-rule` end to end, as a user runs
// them, and every kind of bad input they must refuse with one line and a non-zero exit.
#include <nlohmann/json.hpp>

#include <fstream>

#include "host/classify/classifier.h"
#include "host/io/npy.h"
#include "tests/classify/blobs.h"
#include "tests/support/vk_test.h"

namespace vkt::classify {
namespace {

using test_data::blobs;

struct Files {
  std::string dir, x, y, xv, yv, xt, yt;
};

Files write_data(const std::string& name) {
  Files f;
  f.dir = test::temp_dir(name);
  auto train = blobs(300, 6, {-3, 8, 1000}, 0.3, 50), valid = blobs(100, 6, {-3, 8, 1000}, 0.3, 51),
       test_set = blobs(120, 6, {-3, 8, 1000}, 0.3, 52);
  auto put = [&](const test_data::Labelled& d, const std::string& stem, std::string* xp,
                 std::string* yp) {
    *xp = f.dir + "/" + stem + "_x.npy";
    *yp = f.dir + "/" + stem + "_y.npy";
    io::write_npy<float>(*xp, d.x, {d.rows(), d.dims});
    io::write_npy<int32_t>(*yp, d.y, {d.rows()});
  };
  put(train, "train", &f.x, &f.y);
  put(valid, "valid", &f.xv, &f.yv);
  put(test_set, "test", &f.xt, &f.yt);
  return f;
}

nlohmann::json json_of(const test::CommandResult& r) {
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(r.out);
}

class ClassifierCliTest : public test::VulkanTest {};

TEST_F(ClassifierCliTest, PnnFitPredictRoundTrip) {
  Files f = write_data("cli_pnn");
  auto fit =
      json_of(test::run_vkterrain("classifier fit --kind pnn --train " + f.x + " --labels " + f.y +
                                  " --groups 4,2 --validation " + f.xv + " --validation-labels " +
                                  f.yv + " --pca-var 0.9 --out " + f.dir + "/model --json"));
  EXPECT_EQ(fit["classes"], (std::vector<int32_t>{-3, 8, 1000}));
  EXPECT_EQ(fit["sigma"].size(), 2u);
  EXPECT_TRUE(fit["report"].contains("explained_variance_ratio"));
  for (std::string backend : {"vulkan", "cpu"}) {
    auto pred = json_of(test::run_vkterrain(
        "classifier predict --model " + f.dir + "/model --input " + f.xt + " --out " + f.dir +
        "/p_" + backend + ".npy --labels-out " + f.dir + "/y_" + backend + ".npy --truth " + f.yt +
        " --json --backend " + backend));
    EXPECT_GT(pred["accuracy"].get<double>(), 0.9);
    EXPECT_EQ(pred["backend"], backend);
  }
  std::vector<size_t> shape;
  auto pv = io::read_npy_as<float>(f.dir + "/p_vulkan.npy", &shape);
  EXPECT_EQ(shape, (std::vector<size_t>{120, 3}));
  auto pc = io::read_npy_as<float>(f.dir + "/p_cpu.npy", nullptr);
  for (size_t i = 0; i < pv.size(); ++i) ASSERT_NEAR(pv[i], pc[i], 1e-5);
  auto labels = io::read_npy_as<int32_t>(f.dir + "/y_vulkan.npy", nullptr);
  for (int32_t l : labels) EXPECT_TRUE(l == -3 || l == 8 || l == 1000);
  EXPECT_EQ(labels, io::read_npy_as<int32_t>(f.dir + "/y_cpu.npy", nullptr));
}

TEST_F(ClassifierCliTest, SvmFitPredictMatchesLibsvmModelFile) {
  Files f = write_data("cli_svm");
  auto fit =
      json_of(test::run_vkterrain("classifier fit --kind svm --train " + f.x + " --labels " + f.y +
                                  " --normalise zscore --C 2 --out " + f.dir + "/model --json"));
  EXPECT_GT(fit["report"]["support_vectors"].get<int>(), 0);
  std::ifstream libsvm_file(f.dir + "/model/svm.model");
  std::string first;
  std::getline(libsvm_file, first);
  EXPECT_EQ(first, "svm_type c_svc");
  auto pred =
      json_of(test::run_vkterrain("classifier predict --model " + f.dir + "/model --input " + f.xt +
                                  " --out " + f.dir + "/p.npy --truth " + f.yt + " --json"));
  EXPECT_GT(pred["accuracy"].get<double>(), 0.9);
  // The same model through libsvm itself (CPU) gives the same probabilities.
  ClassifierModel m = load_classifier(f.dir + "/model");
  auto x = io::read_npy_as<float>(f.xt, nullptr);
  auto ref = svm_predict_libsvm(*m.svm, m.pre.apply_cpu(x));
  auto got = io::read_npy_as<float>(f.dir + "/p.npy", nullptr);
  for (size_t i = 0; i < 120; ++i)
    for (uint32_t c = 0; c < 3; ++c) {
      size_t col =
          std::lower_bound(m.labels.begin(), m.labels.end(), m.svm->labels()[c]) - m.labels.begin();
      ASSERT_NEAR(got[i * 3 + col], ref.probabilities[i * 3 + c], 1e-4);
    }
}

TEST_F(ClassifierCliTest, UpdateRuleJsonAndPlot) {
  std::string dir = test::temp_dir("cli_update");
  std::vector<int32_t> truth(24), pred;
  for (int i = 0; i < 24; ++i) truth[i] = i / 8;
  pred = truth;
  pred[3] = 2;
  pred[10] = 0;
  io::write_npy<int32_t>(dir + "/t.npy", truth, {24});
  io::write_npy<int32_t>(dir + "/p.npy", pred, {24});
  auto one = json_of(test::run_vkterrain("update-rule --predicted " + dir + "/p.npy --truth " +
                                         dir + "/t.npy --n 3 --eta 1.0 --json"));
  EXPECT_EQ(one["n"], 3);
  EXPECT_DOUBLE_EQ(one["robustness"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(one["sensitivity"].get<double>(), 3.5);
  EXPECT_EQ(one["max_delay"], 5);
  auto all =
      json_of(test::run_vkterrain("update-rule --predicted " + dir + "/p.npy --truth " + dir +
                                  "/t.npy --pareto --json --plot " + dir + "/plane.svg"));
  EXPECT_EQ(all["n"], 2);
  EXPECT_DOUBLE_EQ(all["eta"].get<double>(), 0.5);
  EXPECT_FALSE(all["pareto"].empty());
  std::ifstream svg(dir + "/plane.svg");
  std::string head;
  std::getline(svg, head);
  EXPECT_EQ(head.rfind("<svg", 0), 0u);
}

void expect_one_line_error(const test::CommandResult& r, const std::string& needle) {
  EXPECT_NE(r.exit_code, 0);
  auto l = test::lines(r.err);
  ASSERT_EQ(l.size(), 1u) << r.err;
  EXPECT_EQ(l[0].rfind("vkterrain: error: ", 0), 0u) << l[0];
  EXPECT_NE(l[0].find(needle), std::string::npos) << l[0];
}

TEST_F(ClassifierCliTest, BadInputGetsOneClearLine) {
  Files f = write_data("cli_bad");
  std::string d = f.dir;
  // Truncated features file.
  {
    auto bytes = io::read_file_bytes(f.x);
    bytes.resize(bytes.size() - 10);
    io::write_file_bytes(d + "/trunc.npy", bytes);
  }
  // NaN in the features, wrong shape (1-D), wrong dtype labels, empty array, label count mismatch.
  std::vector<float> nan_x = {1, 2, NAN, 4};
  io::write_npy<float>(d + "/nan.npy", nan_x, {2, 2});
  io::write_npy<float>(d + "/flat.npy", nan_x, {4});
  io::write_npy<float>(d + "/flabels.npy", nan_x, {4});
  io::write_npy<float>(d + "/empty.npy", std::vector<float>{}, {0, 6});
  io::write_npy<int32_t>(d + "/short_y.npy", std::vector<int32_t>{1, 2, 3}, {3});
  io::write_npy<float>(d + "/wide.npy", std::vector<float>(14), {2, 7});
  std::string fit = "classifier fit --out " + d + "/m ";
  expect_one_line_error(test::run_vkterrain(fit + "--train " + d + "/trunc.npy --labels " + f.y),
                        "trunc.npy");
  expect_one_line_error(test::run_vkterrain(fit + "--train " + d + "/nan.npy --labels " + f.y),
                        "non-finite");
  expect_one_line_error(test::run_vkterrain(fit + "--train " + d + "/flat.npy --labels " + f.y),
                        "2-D");
  expect_one_line_error(test::run_vkterrain(fit + "--train " + d + "/empty.npy --labels " + f.y),
                        "empty");
  expect_one_line_error(
      test::run_vkterrain(fit + "--train " + f.x + " --labels " + d + "/flabels.npy"), "int32");
  expect_one_line_error(
      test::run_vkterrain(fit + "--train " + f.x + " --labels " + d + "/short_y.npy"), "3 labels");
  expect_one_line_error(
      test::run_vkterrain(fit + "--train " + f.x + " --labels " + f.y + " --groups 4,4"), "groups");
  expect_one_line_error(
      test::run_vkterrain(fit + "--train " + f.x + " --labels " + f.y + " --sigma 1,2,3"), "sigma");
  expect_one_line_error(
      test::run_vkterrain(fit + "--train " + f.x + " --labels " + f.y + " --sigma abc"), "--sigma");
  expect_one_line_error(test::run_vkterrain(fit + "--train " + d + "/missing.npy --labels " + f.y),
                        "missing.npy");
  auto unknown = test::run_vkterrain(fit + "--train " + f.x + " --labels " + f.y + " --frobnicate");
  EXPECT_NE(unknown.exit_code, 0);
  EXPECT_EQ(test::lines(unknown.err).size(), 1u);
  // predict: no model, wrong width, corrupt model.json.
  std::string pred = "classifier predict --out " + d + "/p.npy ";
  expect_one_line_error(test::run_vkterrain(pred + "--model " + d + "/nomodel --input " + f.xt),
                        "model.json");
  ASSERT_EQ(
      test::run_vkterrain(fit + "--train " + f.x + " --labels " + f.y + " --sigma 0.3").exit_code,
      0);
  expect_one_line_error(
      test::run_vkterrain(pred + "--model " + d + "/m --input " + d + "/wide.npy"), "7 features");
  std::ofstream(d + "/m/model.json") << "{ \"format\": \"vkterrain-classifier\", \"kind\": ";
  expect_one_line_error(test::run_vkterrain(pred + "--model " + d + "/m --input " + f.xt),
                        "not valid JSON");
  // update-rule: lengths differ, neither rule nor search.
  io::write_npy<int32_t>(d + "/p5.npy", std::vector<int32_t>{1, 1, 2, 2, 2}, {5});
  expect_one_line_error(test::run_vkterrain("update-rule --predicted " + d + "/p5.npy --truth " +
                                            d + "/short_y.npy --pareto"),
                        "3 labels for 5");
  expect_one_line_error(
      test::run_vkterrain("update-rule --predicted " + d + "/p5.npy --truth " + d + "/p5.npy"),
      "--pareto");
  expect_one_line_error(test::run_vkterrain("update-rule --predicted " + d + "/p5.npy --truth " +
                                            d + "/p5.npy --n 3 --eta 1.5"),
                        "eta");
}

}  // namespace
}  // namespace vkt::classify
