// SPDX-License-Identifier: Apache-2.0
// Accelerometer windows as a pipeline-B sensor on real recordings (e.g. González et al. 2017's
// smartphone windows): one feature row per window of vertical acceleration, whatever its length.
//
//   PSD:   linear detrend (removes gravity and the phone's drift), periodic Hann window, one-sided
//          density PSD (spectrum.h, as scipy.signal.periodogram), averaged onto a fixed frequency
//          grid in Hz (default 0:25:1, 25 bands up to Nyquist at 50 Hz; a band holding no bin of a
//          short window is interpolated, spectrum.h's rule), in dB (10 log10, floor -140 dB) as
//          001's accelerometer patches.
//   time:  statistics of the detrended signal d (m/s^2): standard deviation, peak-to-peak,
//          skewness, excess kurtosis, maximum |jerk| (|d[i+1] - d[i]| * rate, m/s^3), RMS jerk,
//          largest and smallest value, mean |d|, crest factor (max |d| / std), zero-crossing rate
//          (per second), the share of |d| above 2 standard deviations, the 5th, 25th, 50th, 75th
//          and 95th percentiles (numpy's linear rule), the jerk's skewness and excess kurtosis, and
//          the autocorrelation sum d[i] d[i+k] / sum d^2 at lags of 1, 2, 3, 5 and 8 samples.
//   patterns: a bag of symbolic patterns (SAX, Lin et al. 2007; González et al.'s bag of words
//          with a codebook fixed in advance instead of learned): the detrended signal divided by
//          its standard deviation, every subsequence of w samples (step 1) reduced to s segment
//          means and each mean coded by the standard normal's equal-probability breakpoints into
//          one of a letters; the share of the subsequences that spell each word. Three scales:
//          w 8 (s 2, a 4: 16 words), w 16 and w 32 (s 4, a 3: 81 words each). The codebook is
//          fixed, so nothing is fitted to the data outside a training fold. A window shorter than
//          w gives zeros at that scale. Names: sax<w>_<word>, letters a, b, c, d low to high.
// The window's length is never a feature: the data set's classes were cut to different lengths,
// so the length (or any sum that grows with it) would leak the label. Every statistic is a mean,
// a rate or an extreme.
#pragma once
#include <span>
#include <string>
#include <vector>

#include "host/spectral/spectrum.h"

namespace vkt::fusion {

struct WindowFeatureOptions {
  double rate_hz = 50;
  spectral::BinGrid grid{0, 25, 1};
  bool patterns = true;  // the bag of symbolic patterns (off: PSD and time statistics only)
};

std::vector<std::string> window_feature_names(const WindowFeatureOptions& options = {});

// One window (at least 8 finite samples) -> window_feature_names().size() features. Throws
// std::invalid_argument naming the fault.
std::vector<float> window_features(std::span<const double> window,
                                   const WindowFeatureOptions& options = {});

// A window from a file: .csv/.txt (one number a line; a non-numeric first line is a header, e.g.
// González's "acc_z"), or .npy 1-D float32/float64. Throws std::runtime_error "<path>: <fault>".
std::vector<double> read_window(const std::string& path);

}  // namespace vkt::fusion
