// SPDX-License-Identifier: Apache-2.0
// The fusion stage of seed 001 (Sec. 3): a majority vote of each sensor's labels per road
// patch, then the chain MRF of 001 Fig. 4 minimised by ICM. Host only (a few hundred nodes).
//
// Majority vote (001 Sec. 3.2, its ref. [12]): the label most samples of the patch carry; a tie
// goes to the tied label with the larger summed SVM probability, then to the smaller id. The
// patch's confidence is the mean, over all of its samples, of the probability the SVM gave the
// winning label (agreement and certainty both raise it). A patch without samples gets label -1
// and confidence 0.
//
// Chain MRF (001 Sec. 3.1-3.6). Labels are one-hot codes (asphalt 1000b, concrete 0100b, grass
// 0010b, gravel 0001b); f(x, y) = 1 when x XOR y is non-zero, i.e. when the labels differ (for
// one-hot codes, the Potts indicator). Nodes: x_i the reset labels, y_i the forward node's labels
// (001: the forward scanner LRF1), and any number of other observation nodes o_k (001: u, w, v,
// the camera's, accelerometer's and downward scanner's; pipeline B puts each sensor of its table
// at its node, sensors.h). Energy (Eq. 5-7):
//   E(x) = Psi + Phi + Lambda
//   Phi    = sum_i r_i f(x_i, y_i)                         r_i: the forward node's confidence
//   Lambda = sum_i sum_k k_k f(x_i, o_k,{i-lag})            k_k: node k's patch confidences
//            (001: k1 f(x_i, u_{i-lag}) + k2 f(x_i, w_{i-lag}) + k3 f(x_i, v_{i-lag}))
//   Psi    = sum_{i>=1} p f(x_i, x_{i-1}),  p = 1             (001 leaves Psi undefined; we read
//            it as the x_i - x_{i-1} clique weighted by p, the only clique left in Fig. 4)
// A missing observation (label -1) contributes nothing. ICM (001 Sec. 3.6): start from x = y
// (where y is missing, from the label with the largest summed weight of the others), visit
// i = 0..n-1 in order, set x_i to the state of lowest energy with all other nodes fixed (so
// both of its Psi cliques count; ties keep the current state), repeat until a sweep changes
// nothing. Every change lowers E strictly, so ICM stops.
//
// Indexing: 001 links x_i to u_{i-1}: its sequences count reports, and the downward sensors'
// record of a road patch sits one report away from the forward scanner's. host/fusion's
// pipeline assigns every sample to the road patch its footprint covers (mount offsets from
// the manifest), so its sequences are aligned by road patch and it fuses with lag = 0; lag = 1
// fuses report-indexed sequences exactly as 001 writes them (tests check both agree).
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace vkt::fusion {

struct PatchLabels {
  std::vector<int32_t> label;     // per patch, -1 = no observation
  std::vector<float> confidence;  // per patch, in [0, 1]
  size_t size() const { return label.size(); }
};

// samples: patch index of each sample (< 0 or >= patches: ignored), its label and its
// probabilities (N x classes, may be empty: then every probability is 1 for the label).
PatchLabels majority_vote(std::span<const int32_t> sample_patch,
                          std::span<const int32_t> sample_label,
                          std::span<const float> sample_probs, size_t patches, int classes);

struct ChainMrf {
  PatchLabels forward;              // y, r
  std::vector<PatchLabels> others;  // o_k, weights k_k (001: u camera, w accelerometer, v LRF2)
  double p = 1.0;
  int lag = 0;  // x_i is linked to others[k][i - lag]
  int classes = 4;
  int max_sweeps = 100;
  // Not 001's: per observation node (0 forward, 1 + k others[k]), empty = f (the Potts
  // indicator, 001), or classes x classes costs c[y * classes + x] >= 0 that replace f(x, y): the
  // term is weight_i c(x_i, y_i). Used with a sensor's confusion (confusion_costs). No entries at
  // all: f for every node; else one per node.
  std::vector<std::vector<double>> cost;
  // ICM's start (chain_mrf_icm): Forward = x = y, the forward scanner's labels (001; the
  // others' weighted choice where it has none); Unary = per patch the label of least unary
  // energy, the weighted vote of all nodes under their weights and costs (Besag's start from the
  // maximum-likelihood labels; ties to y). From a constant y (a forward scanner that gives one
  // label everywhere) ICM cannot leave the constant chain: each single change costs 2 p.
  enum class Start { Forward, Unary } start = Start::Forward;
};

// A sensor's costs from its confusion matrix (rows truth, columns predicted; add-one smoothed
// per row into P(y | x)): c(x, y) = max(0, log P(y | x = y) - log P(y | x)), 0 where x = y. A
// label the sensor gives for several terrains (the accelerometer's "concrete" on asphalt) then
// costs little against those and much against the terrains it never confuses.
std::vector<double> confusion_costs(const std::array<std::array<uint32_t, 4>, 4>& confusion,
                                    int classes = 4);

struct ChainMrfResult {
  std::vector<int32_t> labels;
  double initial_energy = 0, final_energy = 0;
  int sweeps = 0;
  size_t changed = 0;  // labels that differ from y
};

// f(x, y) on one-hot codes: 1 where they differ.
inline int one_hot(int label) { return label < 0 ? 0 : 1 << (3 - label); }  // asphalt -> 1000b
inline double label_differs(int x, int y) { return (one_hot(x) ^ one_hot(y)) != 0 ? 1.0 : 0.0; }

double chain_mrf_energy(const ChainMrf& mrf, std::span<const int32_t> x);
ChainMrfResult chain_mrf_icm(const ChainMrf& mrf);
// Not 001's minimiser, for comparison: the exact minimum of the same energy E (a chain with
// pairwise Potts terms: dynamic programming, Viterbi, O(n classes^2)); ties to the smaller label.
// sweeps = 0; initial_energy is that of x = y as for ICM.
ChainMrfResult chain_mrf_exact(const ChainMrf& mrf);
// Throws std::invalid_argument on mismatched lengths or labels out of range.
void check_chain(const ChainMrf& mrf);

// Sensor reliability (our reading of 001's "weights from the SVM probabilities"; 001 gives no
// formula): a probability is comparable across sensors only once calibrated on held-out data, so
// each sensor's patch confidences are scaled by the log-odds weight of an optimal weighted vote
// of independent classifiers of accuracy a over C classes,
//   w = log(a (C - 1) / (1 - a)),   a clamped into [1/C + eps, 1 - eps]
// (w = 0 at chance, w > 0 and finite for every input; eps = 0.01 caps w at log(99 (C - 1)),
// 5.69 for C = 4: a cross-validated score of 1 on a few dozen training patches is no evidence
// of more than 99 %). Throws std::invalid_argument for a not finite, or classes < 2, eps not in
// (0, 1/2 - 1/(2C)).
inline constexpr double kReliabilityEps = 0.01;
double reliability_weight(double accuracy, int classes = 4, double eps = kReliabilityEps);
// The patch labels with every confidence multiplied by w >= 0 (the MRF weights r_i or k_j).
PatchLabels scaled(const PatchLabels& patches, double w);
// Per label: confidence_i * w[label_i] (labels -1 keep theirs); w one entry per class, each >= 0.
PatchLabels scaled(const PatchLabels& patches, std::span<const double> w);

// Per-terrain recall over the patches where truth >= 0 and mask (if given) is set, and their
// mean over the terrains present ("average", as 001 Table 1). Labels -1 count as wrong.
struct Accuracy {
  std::array<double, 4> per_class{};  // NaN where a terrain has no patch
  std::array<size_t, 4> patches{};
  double average = 0;
};
Accuracy accuracy(std::span<const int32_t> truth, std::span<const int32_t> predicted,
                  std::span<const uint8_t> mask = {});

}  // namespace vkt::fusion
