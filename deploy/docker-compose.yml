# Tendril's services in containers on one computer (or, with the services a
# computer does not run removed, on each). Fast DDS needs the host network
# (discovery and UDP between computers) and host IPC (its shared-memory
# transport between the services of one computer): every service has both.
#
#   docker compose -f deploy/docker-compose.yml up --build
#
# Settings as for systemd (docs/deployment.md): deploy/docker/computer.env,
# the security directory of deploy/pki.sh mounted at /etc/tendril/security.
x-tendril: &tendril
  image: tendril:latest
  build:
    context: ..
    dockerfile: deploy/docker/Dockerfile
  network_mode: host
  ipc: host
  restart: on-failure
  stop_signal: SIGINT
  env_file: docker/computer.env
  volumes:
    - ${TENDRIL_SECURITY_DIR:-./security}:/etc/tendril/security:ro

services:
  sim:
    <<: *tendril
    command: tendril-sim --scene /opt/tendril/deploy/scenes/teapot_u.yaml
  executor:
    <<: *tendril
    # Streams from a SCHED_FIFO thread with memory locked (--realtime).
    command: tendril-executor --scene /opt/tendril/deploy/scenes/teapot_u.yaml --realtime 80
    cap_add: [SYS_NICE, IPC_LOCK]
    ulimits:
      rtprio: 90
      memlock: -1
  perception:
    <<: *tendril
    command: tendril-perception --scene /opt/tendril/deploy/scenes/teapot_u.yaml
  planner:
    <<: *tendril
    command: tendril-planner --visibility mesh
