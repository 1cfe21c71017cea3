// SPDX-License-Identifier: Apache-2.0
// The runtime in one include.
#pragma once
#include "runtime/backend.h"
#include "runtime/buffer.h"
#include "runtime/command_list.h"
#include "runtime/context.h"
#include "runtime/error.h"
#include "runtime/kernel.h"
#include "runtime/profiler.h"
