# Deployment checks (deploy/, Dockerfile): yamllint, and the cross-file agreement of ports, image
# name, user, volumes and grace periods (check_manifests.py). The image itself is built and run by
# deploy/image-e2e.sh, a separate CI stage (needs root and podman).

# A Python 3 with PyYAML (Debian's python3-yaml): prefer the system interpreter, which has it.
find_program(SLITHERS_DEPLOY_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT SLITHERS_DEPLOY_PYTHON)
  find_program(SLITHERS_DEPLOY_PYTHON NAMES python3 REQUIRED)
endif()
find_program(SLITHERS_YAMLLINT yamllint)

if(SLITHERS_YAMLLINT)
  add_test(NAME DeployYamllint
           COMMAND ${SLITHERS_YAMLLINT} --strict -c ${PROJECT_SOURCE_DIR}/.yamllint ${PROJECT_SOURCE_DIR}/deploy)
else()
  # Fails visibly rather than silently skipping: yamllint is in scripts/install-deps.sh test.
  add_test(NAME DeployYamllint COMMAND ${CMAKE_COMMAND} -E echo "yamllint not found (scripts/install-deps.sh test)")
  set_tests_properties(DeployYamllint PROPERTIES WILL_FAIL ON)
endif()

add_test(NAME DeployManifestsAgree
         COMMAND ${SLITHERS_DEPLOY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_manifests.py ${PROJECT_SOURCE_DIR})

# Offline rendering of deploy/k8s and deploy/k8s-tls with `kubectl kustomize` (Debian's
# kubernetes-client, from scripts/install-deps.sh test; fails when kubectl is absent).
add_test(NAME DeployKustomizeRenders
         COMMAND ${SLITHERS_DEPLOY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_manifests.py ${PROJECT_SOURCE_DIR}
                 --kustomize)

# deploy/compose.yaml against a real Compose implementation's schema (docker-compose 1.29, Debian's
# docker-compose package, offline: `config -q` only parses and validates). Fails when absent:
# scripts/install-deps.sh test installs it.
find_program(SLITHERS_DOCKER_COMPOSE docker-compose)
if(SLITHERS_DOCKER_COMPOSE)
  add_test(NAME DeployComposeConfig
           COMMAND ${SLITHERS_DOCKER_COMPOSE} --project-directory ${PROJECT_SOURCE_DIR}/deploy
                   -f ${PROJECT_SOURCE_DIR}/deploy/compose.yaml config -q)
else()
  add_test(NAME DeployComposeConfig COMMAND ${CMAKE_COMMAND} -E echo "docker-compose not found (scripts/install-deps.sh test)")
  set_tests_properties(DeployComposeConfig PROPERTIES WILL_FAIL ON)
endif()

# The shell scripts of deploy/ parse, and pass shellcheck when it is installed.
find_program(SLITHERS_SHELLCHECK shellcheck)
foreach(script make-base-images image-e2e)
  if(SLITHERS_SHELLCHECK)
    add_test(NAME DeployScript-${script}
             COMMAND ${SLITHERS_SHELLCHECK} -x -S warning ${PROJECT_SOURCE_DIR}/deploy/${script}.sh)
  else()
    add_test(NAME DeployScript-${script} COMMAND bash -n ${PROJECT_SOURCE_DIR}/deploy/${script}.sh)
  endif()
endforeach()
set_tests_properties(DeployYamllint DeployManifestsAgree DeployKustomizeRenders DeployComposeConfig
                     DeployScript-make-base-images DeployScript-image-e2e PROPERTIES LABELS deploy)
