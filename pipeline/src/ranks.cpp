// MPI ranks of `mpirun -np N voidwave pipeline` (optional: built when Open MPI is found).
#include <cstdlib>
#include <string>

#include "study_state.hpp"
#include "voidwave/common/error.hpp"

#ifdef VOIDWAVE_HAVE_MPI
#include <mpi.h>
#endif

namespace voidwave::pipeline {
namespace {

[[maybe_unused]] bool launched_by_mpirun() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(v)) return true;
  return false;
}

}  // namespace

bool built_with_mpi() {
#ifdef VOIDWAVE_HAVE_MPI
  return true;
#else
  return false;
#endif
}

Ranks::Ranks() {
#ifdef VOIDWAVE_HAVE_MPI
  if (launched_by_mpirun()) {
    int initialised = 0;
    MPI_Initialized(&initialised);
    if (!initialised) MPI_Init(nullptr, nullptr), owner_ = true;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
#else
  const char* n = std::getenv("OMPI_COMM_WORLD_SIZE");
  if (n && std::atoi(n) > 1)
    throw InputError(
        "voidwave was built without MPI (Open MPI not found at configure time): "
        "under mpirun -np " +
        std::string(n) +
        " every process would run the whole "
        "pipeline into the same directory; install libopenmpi-dev and rebuild, or "
        "run without mpirun");
#endif
}

Ranks::~Ranks() {
#ifdef VOIDWAVE_HAVE_MPI
  if (owner_) MPI_Finalize();
#endif
}

int Ranks::max_status(int status) const {
#ifdef VOIDWAVE_HAVE_MPI
  if (size_ > 1) {
    int out = status;
    MPI_Allreduce(&status, &out, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    return out;
  }
#endif
  return status;
}

}  // namespace voidwave::pipeline
