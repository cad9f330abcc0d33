# Reach: reach-server replicas and one trainer (docs/containers.md).
#   docker compose -f docker/compose.yaml up --build --scale server=2 --abort-on-container-exit \
#     --exit-code-from trainer
# Works with docker compose v2 and docker-compose 1.29 (also against podman's API socket).
# Settings (environment or docker/.env):
#   REACH_EPISODES     training episodes (default: the experiment's, 18000 for default)
#   REACH_EXPERIMENT   config name in rl_client/experiments/ (default: default)
#   REACH_SEED, REACH_SET (space separated key=value overrides)
#   REACH_RUNS_DIR     host directory for results and checkpoints (default: ../runs, i.e. the
#                      repository's runs/); written as REACH_UID:REACH_GID (default 10001)
#   REACH_SERVER_THREADS  BatchStep threads per replica (default 0: all cores it sees)
#   REACH_TAG          image tag (default latest)
services:
  server:
    image: reach-server:${REACH_TAG:-latest}
    build:
      context: ..
      dockerfile: docker/Dockerfile
      target: server
    # No container_name and no published port: replicas only talk on the compose network,
    # so --scale server=N starts N of them without a name or host-port clash.
    command:
      - --listen=0.0.0.0:50051
      # Plaintext on the compose network only (no port is published); TLS: docs/remote.md.
      - --allow-remote
      - --insecure
      - --threads=${REACH_SERVER_THREADS:-0}
      - --max-sessions=64
      - --log-level=info
    expose:
      - "50051"
    healthcheck:
      # grpc.health.v1 Check (service ""), as the image's HEALTHCHECK (docs/containers.md).
      test: ["CMD", "reach-health-probe", "--addr", "127.0.0.1:50051", "--timeout-ms", "2000"]
      interval: 5s
      timeout: 3s
      retries: 3
      start_period: 10s
    read_only: true
    cap_drop: [ALL]
    security_opt: ["no-new-privileges:true"]
    stop_signal: SIGTERM

  trainer:
    image: reach-agent:${REACH_TAG:-latest}
    build:
      context: ..
      dockerfile: docker/Dockerfile
      target: agent
    depends_on:
      server:
        condition: service_healthy
    environment:
      # reach-agent resolves the service name into one server per replica (and again when it
      # recovers from a lost one); the entrypoint waits for REACH_MIN_SERVERS of them.
      REACH_SERVERS: dns:///server:50051
      REACH_MIN_SERVERS: ${REACH_MIN_SERVERS:-1}
      REACH_CONFIG: /opt/reach/experiments/${REACH_EXPERIMENT:-default}.yaml
      REACH_OUT: /runs/${REACH_EXPERIMENT:-default}
      REACH_EPISODES: ${REACH_EPISODES:-}
      REACH_SEED: ${REACH_SEED:-}
      REACH_SET: ${REACH_SET:-}
    user: "${REACH_UID:-10001}:${REACH_GID:-10001}"
    volumes:
      - ${REACH_RUNS_DIR:-../runs}:/runs
    read_only: true
    tmpfs: [/tmp]
    cap_drop: [ALL]
    security_opt: ["no-new-privileges:true"]
    restart: "no"

  # The browser front end (a profile of its own: `up` without it starts server and trainer only).
  # scripts/setup-web.sh first (the image takes the page's libraries from web/node_modules), then
  #   REACH_TOKEN=$(openssl rand -hex 16) docker compose -f docker/compose.yaml --profile web \
  #     up --build server web
  # then open http://127.0.0.1:8080/?token=$REACH_TOKEN
  web:
    profiles: ["web"]
    image: reach-web:${REACH_TAG:-latest}
    build:
      context: ..
      dockerfile: docker/Dockerfile
      target: web
    depends_on:
      server:
        condition: service_healthy
    environment:
      # reach-web refuses to start without one (at least 16 characters).
      REACH_TOKEN: ${REACH_TOKEN:-}
    command:
      - --listen=0.0.0.0:8080
      # Plaintext behind the host's loopback port only; the token guards the page.
      - --allow-remote
      - --insecure
      - --server=server:50051
    ports:
      - "127.0.0.1:${REACH_WEB_PORT:-8080}:8080"
    user: "${REACH_UID:-10001}:${REACH_GID:-10001}"
    volumes:
      - ${REACH_RUNS_DIR:-../runs}:/runs
    read_only: true
    tmpfs: [/tmp]
    cap_drop: [ALL]
    security_opt: ["no-new-privileges:true"]
