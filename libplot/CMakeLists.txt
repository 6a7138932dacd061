# Every picture (envelopes, trajectories, the Fig. 6 sweep, the endoscope view): the only library
# that links OpenCV (Embree too: the endoscope view casts rays at the mesh, on libenvelope's
# Embree set-up fg_envelope_embree, which is geometry + Embree only). Builds on geometry and
# formats; knows nothing else of libenvelope, nothing of libsafety.
file(GLOB FG_PLOT_SRC CONFIGURE_DEPENDS src/*.cpp)
add_library(fg_plot STATIC ${FG_PLOT_SRC})
target_include_directories(fg_plot PUBLIC include)
target_link_libraries(fg_plot PUBLIC fg_geometry fg_formats PRIVATE fg::opencv fg_envelope_embree embree fg_warnings)
fg_add_gtests(fg_plot tests fg::opencv embree)
