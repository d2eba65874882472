// Validation of a stored libsvm model text before libsvm reads it. libsvm's own reader trusts
// every count it reads (nr_class, total_sv, nr_sv, one line per support vector): a negative
// count is passed to malloc, nr_sv counts that do not sum to total_sv make svm_predict read
// past its arrays, and a missing line makes it dereference NULL. A model file's CRC proves
// that its bytes are the ones written, not that the writer was libsvm: so every count and
// index is checked here first.
#pragma once

#include <cstddef>
#include <string>

#include "posecast/core/status.h"

namespace posecast {

/// Checks that `text` is a C-SVC model with an RBF kernel whose header counts agree with each
/// other and with its support vectors: 1 <= nr_class <= `max_classes`, total_sv >= 1, nr_class
/// labels, nr_class * (nr_class - 1) / 2 rho values, nr_class non-negative nr_sv counts summing
/// to total_sv, then exactly total_sv lines, none empty, of nr_class - 1 finite coefficients and
/// "index:value" pairs with 1 <= index <= `dimension`, increasing. Errors
/// and name the key or the support vector line, e.g. "SVM model: libsvm text: 'nr_sv' sums to 5,
/// 'total_sv' is 7".
Status CheckLibsvmModelText(const std::string& text, int dimension, size_t max_classes);

}  // namespace posecast
