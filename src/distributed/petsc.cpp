// The PETSc/SLEPc session and error translation (coevo::petsc).
#include "coevo/distributed/petsc.hpp"

#include <slepcsys.h>

namespace coevo::distributed {

void check(PetscErrorCode ec, const char* what) {
  if (ec == 0) return;
  const char* text = nullptr;
  (void)PetscErrorMessage(ec, &text, nullptr);
  throw petsc_error(std::string(what) + ": PETSc error " + std::to_string(static_cast<int>(ec)) +
                    (text != nullptr ? std::string(" (") + text + ")" : std::string()));
}

Session::Session(int* argc, char*** argv) {
  int up = 0;
  MPI_Initialized(&up);
  m_owns_mpi = up == 0;
  if (m_owns_mpi) MPI_Init(argc, argv);
  check(SlepcInitialize(argc, argv, nullptr, nullptr), "SlepcInitialize");
}

Session::~Session() {
  (void)SlepcFinalize();
  // MPI started here is ended here (SLEPc ends only what it started; PETSc's view of who started
  // MPI is not reliable when PETSc is initialised through SLEPc)
  int down = 0;
  MPI_Finalized(&down);
  if (m_owns_mpi && down == 0) MPI_Finalize();
}

int rank(MPI_Comm comm) {
  int r = 0;
  MPI_Comm_rank(comm, &r);
  return r;
}

int size(MPI_Comm comm) {
  int s = 1;
  MPI_Comm_size(comm, &s);
  return s;
}

}  // namespace coevo::distributed
