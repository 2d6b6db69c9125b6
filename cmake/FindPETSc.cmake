# FindPETSc: PETSc and SLEPc (real, double) with MPI -> imported targets PETSc::PETSc, SLEPc::SLEPc
# (both carrying MPI::MPI_CXX), PETSc_FOUND, PETSc_VERSION, SLEPc_VERSION.
# Debian 12 (petsc-dev 3.18, slepc-dev 3.18, libopenmpi-dev) ships pkg-config files named PETSc
# and SLEPc and no CMake configs; PETSC_DIR / SLEPC_DIR (with lib/pkgconfig) are honoured first.
include(FindPackageHandleStandardArgs)
find_package(PkgConfig QUIET)
# the C API through the C++ compiler (the project enables CXX only); no MPI C++ bindings
if(NOT DEFINED MPI_CXX_SKIP_MPICXX)
  set(MPI_CXX_SKIP_MPICXX TRUE)
endif()
find_package(MPI QUIET COMPONENTS CXX)
set(_coevo_petsc_ok FALSE)
if(PKG_CONFIG_FOUND)
  foreach(_d IN ITEMS "$ENV{PETSC_DIR}" "$ENV{SLEPC_DIR}")
    if(_d AND EXISTS "${_d}/lib/pkgconfig")
      set(ENV{PKG_CONFIG_PATH} "${_d}/lib/pkgconfig:$ENV{PKG_CONFIG_PATH}")
    endif()
  endforeach()
  pkg_check_modules(_coevo_PETSC QUIET IMPORTED_TARGET GLOBAL PETSc)
  pkg_check_modules(_coevo_SLEPC QUIET IMPORTED_TARGET GLOBAL SLEPc)
endif()
set(PETSc_VERSION "${_coevo_PETSC_VERSION}")
set(SLEPc_VERSION "${_coevo_SLEPC_VERSION}")
find_package_handle_standard_args(PETSc
  REQUIRED_VARS _coevo_PETSC_FOUND _coevo_SLEPC_FOUND MPI_CXX_FOUND
  VERSION_VAR PETSc_VERSION
  REASON_FAILURE_MESSAGE "needs pkg-config files PETSc and SLEPc and an MPI (Debian: petsc-dev slepc-dev libopenmpi-dev openmpi-bin)")
if(PETSc_FOUND AND NOT TARGET PETSc::PETSc)
  add_library(PETSc::PETSc INTERFACE IMPORTED)
  set_target_properties(PETSc::PETSc PROPERTIES INTERFACE_LINK_LIBRARIES "PkgConfig::_coevo_PETSC;MPI::MPI_CXX")
  # libmpi first in every consumer's DT_NEEDED list: Debian's sequential MUMPS (pulled in by Ipopt
  # through coevo::coevo) defines stub MPI_Init / MPI_Comm_rank / MPI_Finalize, and the first
  # library defining a symbol wins at run time (every rank then believes it is alone). Link
  # options come before the objects and libraries on the link line.
  if(MPI_mpi_LIBRARY)
    set_property(TARGET PETSc::PETSc PROPERTY INTERFACE_LINK_OPTIONS "LINKER:--no-as-needed" "${MPI_mpi_LIBRARY}")
  endif()
  add_library(SLEPc::SLEPc INTERFACE IMPORTED)
  set_target_properties(SLEPc::SLEPc PROPERTIES INTERFACE_LINK_LIBRARIES "PkgConfig::_coevo_SLEPC;PETSc::PETSc")
endif()
