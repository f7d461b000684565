# OpenVDB from Debian's libopenvdb-dev as the imported target OpenVDB::openvdb. Debian ships a
# FindOpenVDB.cmake that brings its own FindTBB, which would replace oneTBB's CMake package, so the
# library and its headers are found directly; it links oneTBB and Imath (the half type).
find_package(TBB 2021 CONFIG REQUIRED)
find_package(Imath CONFIG REQUIRED)
find_path(OPENVDB_INCLUDE_DIR openvdb/openvdb.h REQUIRED)
find_library(OPENVDB_LIBRARY openvdb REQUIRED)
if(NOT TARGET OpenVDB::openvdb)
  add_library(OpenVDB::openvdb UNKNOWN IMPORTED)
  set_target_properties(OpenVDB::openvdb PROPERTIES
    IMPORTED_LOCATION "${OPENVDB_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${OPENVDB_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "TBB::tbb;Imath::Imath")
endif()
