# Finds what libsdfcloth needs. Kept in one file so that sdfclothConfig.cmake can
# reuse the same lookups for installed-package consumers (see cmake/sdfclothConfig.cmake.in).

# Debian ships FindOpenVDB.cmake in its multiarch cmake/OpenVDB folder.
foreach(_dir /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB /usr/lib/cmake/OpenVDB
             /usr/local/lib/cmake/OpenVDB)
  if(EXISTS "${_dir}/FindOpenVDB.cmake")
    list(APPEND CMAKE_MODULE_PATH "${_dir}")
  endif()
endforeach()

find_package(OpenVDB REQUIRED COMPONENTS openvdb)
find_package(TBB REQUIRED)
find_package(Threads REQUIRED)
