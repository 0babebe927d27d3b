# One gtest executable per source folder (tests/<folder>/*_test.cc), tests discovered by ctest.
# Benchmarks: tests/bench/<name>_bench.cc -> bodyspace-bench-<name> (Google Benchmark or a
# main of its own writing JSON); they are built by `make bench`, never run by ctest.
include(GoogleTest)
foreach(folder io hw learn datasets perception plan)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cc)
  if(test_sources)
    add_executable(bodyspace_${folder}_tests ${test_sources})
    # Tests may build their fixtures with the layers below and beside their folder (a learn
    # test compares with hw's true kinematics, for instance).
    target_link_libraries(bodyspace_${folder}_tests PRIVATE bodyspace_${folder} bodyspace_datasets
                          bodyspace_hw bodyspace_io GTest::gtest GTest::gtest_main GTest::gmock)
    target_compile_definitions(bodyspace_${folder}_tests PRIVATE
      BODYSPACE_TEST_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
      BODYSPACE_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    # Labelled by folder, so the sanitizer runs can pick folders (ctest -L '^(io|hw)$').
    gtest_discover_tests(bodyspace_${folder}_tests DISCOVERY_TIMEOUT 60
                         PROPERTIES ENVIRONMENT "BODYSPACE_QUIET=1" LABELS ${folder})
  endif()
endforeach()

if(BODYSPACE_BUILD_BENCHMARKS)
  file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*_bench.cc)
  foreach(src ${bench_sources})
    get_filename_component(name ${src} NAME_WE)
    string(REGEX REPLACE "_bench$" "" name ${name})
    string(REPLACE "_" "-" name ${name})
    add_executable(bodyspace-bench-${name} EXCLUDE_FROM_ALL ${src})
    # Benchmarks may use any folder; plan links them all.
    target_link_libraries(bodyspace-bench-${name} PRIVATE bodyspace_plan benchmark::benchmark)
    add_dependencies(benchmarks bodyspace-bench-${name})
  endforeach()
endif()

# Ceres Solver is a benchmark-only dependency (Debian libceres-dev): the body-model benchmark
# compares learn/'s Levenberg-Marquardt with Ceres' dense normal Cholesky LM. The Ceres side is
# a helper executable built for generic x86-64 like the Debian library (linking libceres into
# -march=native code mixes Eigen's alignment assumptions); it compiles the one learn/ file it
# needs itself.
if(TARGET bodyspace-bench-body-model)
  # The epoch floor's reference includes OpenBLAS's own threaded syrk when learn/ uses OpenBLAS.
  target_link_libraries(bodyspace-bench-body-model PRIVATE bodyspace_blas)
  find_package(Ceres QUIET)
  if(Ceres_FOUND)
    add_executable(bodyspace-bench-body-model-ceres EXCLUDE_FROM_ALL
                   ${CMAKE_CURRENT_SOURCE_DIR}/bench/body_model_ceres.cc
                   ${PROJECT_SOURCE_DIR}/learn/mlp.cc)
    target_include_directories(bodyspace-bench-body-model-ceres PRIVATE ${PROJECT_SOURCE_DIR})
    target_compile_options(bodyspace-bench-body-model-ceres PRIVATE -march=x86-64 -mtune=generic)
    target_link_libraries(bodyspace-bench-body-model-ceres PRIVATE Ceres::ceres Eigen3::Eigen)
    add_dependencies(bodyspace-bench-body-model bodyspace-bench-body-model-ceres)
  endif()
endif()

# notebooks_docs/cli.md is generated from the stages' --help (`make cli-doc`); this fails when
# a stage's flags changed and the reference was not regenerated.
add_test(NAME Docs.CliReferenceIsCurrent
         COMMAND ${PROJECT_SOURCE_DIR}/.ci/cli-doc ${CMAKE_BINARY_DIR} --check
                 ${PROJECT_SOURCE_DIR}/notebooks_docs/cli.md)

# The sweep (workflow/Snakefile) planned by Snakemake locally and under the Slurm and
# Kubernetes profiles: dry runs, there is no cluster here.
add_test(NAME Workflow.DryRun
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/workflow/dry_run.sh ${PROJECT_SOURCE_DIR})

# The folders' dependencies point one way (io <- hw, learn <- datasets, perception <- plan).
add_test(NAME Architecture.IncludesPointDown
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/include_direction.cmake)
