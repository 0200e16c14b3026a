# Finds libsdfcloth's public dependencies for the build (cmake/sdfclothConfig.cmake.in makes
# the same lookups, with find_dependency, for consumers of the installed package).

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
