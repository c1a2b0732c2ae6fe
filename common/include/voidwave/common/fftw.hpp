#pragma once
// FFTW's buffers and plans with owners (fftw_free, fftw_destroy_plan when they go): the one
// RAII wrapper of the transforms in common/spectra.cpp and linear-stability/impulse.cpp.
#include <fftw3.h>

#include <memory>
#include <type_traits>

namespace voidwave {

struct FftwFree {
  void operator()(void* p) const { fftw_free(p); }
};
struct FftwDestroyPlan {
  void operator()(fftw_plan p) const { fftw_destroy_plan(p); }
};
// fftw_alloc_real(n) as FftwBuffer<double>, fftw_alloc_complex(n) as FftwBuffer<fftw_complex>.
template <class T>
using FftwBuffer = std::unique_ptr<T[], FftwFree>;
using FftwPlan = std::unique_ptr<std::remove_pointer_t<fftw_plan>, FftwDestroyPlan>;

}  // namespace voidwave
