# slithers_core: Lie groups, robot models, kinematics, the per-step planner, paths, metrics.
# Knows nothing of the network: no gRPC, no Protobuf (CI greps for them).
#   include/slithers/core/  lie/, model/ (models, URDF import), kinematics/, optim/ (step.hpp the
#                           state and step data, options.hpp the options and resolve(),
#                           planner.hpp the step planner and run()), path/, metrics/, io/ (files,
#                           path CSV, trajectory CSV), result.hpp (Error with its field path)
#   src/                    one source per header; the solver backends (newton_solver.cpp,
#                           sl2qp_solver.cpp over sqp_common.hpp, nlopt_solver.cpp) share the
#                           private step problem of planner_problem.hpp; the lookahead solver
#                           (horizon_solver.cpp) builds on the same kinematics and step box
find_package(fmt REQUIRED)

add_library(slithers_core
  src/file.cpp
  src/horizon_solver.cpp
  src/kinematics.cpp
  src/metrics.cpp
  src/model.cpp
  src/newton_solver.cpp
  src/nlopt_solver.cpp
  src/options.cpp
  src/path.cpp
  src/path_csv.cpp
  src/planner.cpp
  src/result.cpp
  src/singularity.cpp
  src/sl2qp_solver.cpp
  src/step.cpp
  src/trajectory_csv.cpp
  src/urdf.cpp
  src/urdf_parse.cpp)
add_library(slithers::core ALIAS slithers_core)
target_include_directories(slithers_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(slithers_core PUBLIC Eigen3::Eigen PRIVATE PkgConfig::NLOPT fmt::fmt)
set_target_properties(slithers_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
slithers_enable_warnings(slithers_core)

# URDF import lives in its own translation unit set but in the same library (urdfdom is PRIVATE).
# Debian's liburdfdom-dev ships urdfdom-config.cmake with imported targets; link only the model
# parser (its target brings console_bridge, tinyxml and urdfdom_headers), not the sensor/world/
# model_state libraries that ${urdfdom_LIBRARIES} lists and the runtime image does not install.
# Required: URDF import is part of the product (scripts/install-deps.sh build installs it).
find_package(urdfdom REQUIRED)
if(NOT TARGET urdfdom::urdfdom_model)
  message(FATAL_ERROR "urdfdom has no target urdfdom::urdfdom_model (apt install liburdfdom-dev)")
endif()
target_link_libraries(slithers_core PRIVATE urdfdom::urdfdom_model)
