#pragma once
/// GSL's default error handler aborts the process. rdea turns it off once, before its first GSL
/// call, and checks return values instead; every class that calls GSL calls this.

#include <gsl/gsl_errno.h>

namespace rdea::uq {

inline void gsl_errors_return_codes() {
  static const bool off = [] {
    gsl_set_error_handler_off();
    return true;
  }();
  (void)off;
}

}  // namespace rdea::uq
