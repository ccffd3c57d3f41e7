# Qt widgets of Sightline: one class per pane/panel, VTK views, cv::Mat -> QImage.
# Depends on core only through its public headers (DESIGN.md: app -> widgets -> core).
set(CMAKE_AUTOMOC ON)
set(CMAKE_AUTORCC ON)
find_package(Qt5 5.15 REQUIRED COMPONENTS Widgets)
# Debian's VTK links MPI::MPI_C (see PLATFORM.md); C is enabled at the top level.
find_package(MPI COMPONENTS C)
find_package(VTK REQUIRED COMPONENTS
  GUISupportQt RenderingOpenGL2 RenderingCore InteractionStyle FiltersSources FiltersGeneral
  CommonCore CommonDataModel)
# Gamepad driving (issue 11). Required: Debian 12's libsdl2-dev ships SDL2Config.cmake.
find_package(SDL2 REQUIRED CONFIG)

file(GLOB widget_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
file(GLOB widget_hdrs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/include/sightline/widgets/*.hpp)
add_library(sightline_widgets STATIC ${widget_srcs} ${widget_hdrs}
            ${CMAKE_SOURCE_DIR}/resources/sightline.qrc)
add_library(sightline::widgets ALIAS sightline_widgets)
target_include_directories(sightline_widgets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sightline_widgets PUBLIC sightline::core Qt5::Widgets ${VTK_LIBRARIES}
                      PRIVATE sightline_warnings SDL2::SDL2)
# The report figure names the version even when the app did not set one (tests).
target_compile_definitions(sightline_widgets PRIVATE SIGHTLINE_WIDGETS_VERSION="${PROJECT_VERSION}")
vtk_module_autoinit(TARGETS sightline_widgets MODULES ${VTK_LIBRARIES})
