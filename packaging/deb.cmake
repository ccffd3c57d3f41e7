# `cpack -G DEB` in the build folder makes sightline_<version>_amd64.deb.
if(SIGHTLINE_BUILD_GUI)
  install(FILES ${CMAKE_CURRENT_LIST_DIR}/sightline.desktop DESTINATION share/applications)
  install(FILES ${CMAKE_CURRENT_LIST_DIR}/io.github.sightline.metainfo.xml DESTINATION share/metainfo)
  install(FILES ${CMAKE_CURRENT_LIST_DIR}/sightline.svg DESTINATION share/icons/hicolor/scalable/apps)
endif()
install(DIRECTORY ${CMAKE_SOURCE_DIR}/resources/presets ${CMAKE_SOURCE_DIR}/resources/scenarios
        DESTINATION share/sightline OPTIONAL)

set(CPACK_PACKAGE_NAME sightline)
set(CPACK_PACKAGE_VENDOR "Sightline developers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Monocular-camera obstacle avoidance workbench for small indoor robots")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "Sightline developers")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_GENERATOR DEB)
include(CPack)
