# Installers. One file per installer type; only the Debian package for now.
include(${CMAKE_CURRENT_SOURCE_DIR}/deb.cmake)
