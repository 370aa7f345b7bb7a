add_executable(tryon
  main.cpp
  cli_common.cpp
  cmd_info.cpp
  cmd_convert.cpp
  cmd_motion.cpp
  cmd_verify.cpp
  cmd_mhclo.cpp
  cmd_bind.cpp
  cmd_generate.cpp
  cmd_rig.cpp
  cmd_render.cpp
  cmd_report.cpp
  cmd_reshape.cpp
  cmd_refit.cpp
  cmd_animate.cpp
  cmd_batch.cpp
  progress.cpp)
target_link_libraries(tryon PRIVATE tryon::body tryon::reshape tryon::io tryon::validate tryon::motion tryon::verify tryon::bind tryon::rig tryon::refit tryon::render tryon::report tryon::pipeline tryon::batch CLI11::CLI11 nlohmann_json::nlohmann_json)
tryon_warnings(tryon)
install(TARGETS tryon EXPORT tryonTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
