// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The library's kernels: the vector path where the compiler has GCC/Clang vector extensions,
// unless the CMake option TRUCKMPC_QP_SCALAR_KERNELS forces the portable scalar path.
#if defined(__GNUC__) && !defined(TRUCKMPC_QP_SCALAR_KERNELS)
#define TRUCKMPC_QP_KERNEL_VECTOR 1
#else
#define TRUCKMPC_QP_KERNEL_VECTOR 0
#endif
#define TRUCKMPC_QP_KERNEL_NAMESPACE detail
#include "qp/detail/qp_kernels_impl.inc"

namespace truckmpc::qp::detail {

bool kernelsUseVectorExtensions() noexcept {
  return TRUCKMPC_QP_KERNEL_VECTOR != 0;
}

}  // namespace truckmpc::qp::detail
