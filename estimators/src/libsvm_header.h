// The header of a libsvm model text, checked before libsvm reads it: libsvm's reader prints its
// complaints about a malformed header on stderr itself (not through
// svm_set_print_string_function), so posecast refuses such a text with a message of its own
// and libsvm only ever sees a header it reads silently.
#pragma once

#include <string_view>

#include "posecast/core/status.h"

namespace posecast {

/// Checks the lines up to "SV" as libsvm 3.x's svm_load_model() reads them: every key known
/// (svm_type, kernel_type, degree, gamma, coef0, nr_class, total_sv, rho, label, probA, probB,
/// nr_sv), svm_type and kernel_type one of libsvm's names, every value a number, nr_class
/// before the lists that depend on it and each list as long as nr_class makes it, and an "SV"
/// line. The whole text must be plain: a control byte other than tab, CR and LF (a NUL would end
/// libsvm's line early) is refused. The error names the line and the key. The support vectors
/// are not looked at otherwise.
Status CheckLibsvmHeader(std::string_view text);

}  // namespace posecast
