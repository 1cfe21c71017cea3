// SPDX-License-Identifier: Apache-2.0
// The RBF C-SVC, one concept per file: the model, its fit and its predictions (svm_model.h), the
// model resident on a device (svm_predictor.h), (C, gamma) selection by grouped cross-validation
// (svm_grid.h) and Platt's sigmoids fitted on grouped folds (svm_platt.h).
#pragma once
#include "host/classify/svm_grid.h"
#include "host/classify/svm_model.h"
#include "host/classify/svm_platt.h"
#include "host/classify/svm_predictor.h"
