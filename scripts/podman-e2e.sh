#!/usr/bin/env bash
# End-to-end check of the container path with podman: base image (debootstrap, if missing),
# both images, podman's Docker-API socket, docker/compose.yaml with N server replicas and a
# short training run; checks that eval.json landed on the host, then tears everything down.
#
# Usage: scripts/podman-e2e.sh [--episodes N] [--replicas N] [--keep] [--allow-skip]
#   --episodes N   training episodes (default 4000: the default experiment starts updating
#                  after 2000, so fewer evaluate an untrained policy)
#   --replicas N   reach-server replicas (default 2)
#   --keep         leave the run directory (its path is printed); the stack is always removed
#   --allow-skip   exit 0 (after saying why) where containers cannot run here; without it
#                  that is a failure
# Needs root for the missing packages (podman, runc, docker-compose, debootstrap, ... are
# installed with apt-get when absent) and for rootful podman. CONTAINERS_CONF defaults to
# docker/containers.conf (runc, explicit ulimits, netavark).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

episodes=4000
replicas=2
keep=0
allow_skip=0
while [ $# -gt 0 ]; do
  case "$1" in
    --episodes) episodes="$2"; shift 2 ;;
    --replicas) replicas="$2"; shift 2 ;;
    --keep) keep=1; shift ;;
    --allow-skip) allow_skip=1; shift ;;
    -h|--help) sed -n '2,17p' "$0"; exit 0 ;;
    *) echo "podman-e2e: unknown argument $1" >&2; exit 2 ;;
  esac
done

log() { echo "podman-e2e: $*" >&2; }
fail() { log "FAILED: $*"; exit 1; }
skip() {
  if [ "$allow_skip" = 1 ]; then
    log "SKIPPED: $* (--allow-skip given: exit 0)"
    exit 0
  fi
  fail "$* (containers cannot run here; pass --allow-skip to accept skipping)"
}

start=$(date +%s)
export CONTAINERS_CONF="${CONTAINERS_CONF:-$root/docker/containers.conf}"
PACKAGES=(podman runc uidmap slirp4netns fuse-overlayfs netavark aardvark-dns iptables
  docker-compose debootstrap)

install_missing() {
  local missing=()
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  command -v apt-get >/dev/null || skip "no apt-get to install ${missing[*]}"
  [ "$(id -u)" -eq 0 ] || skip "not root: cannot install ${missing[*]} or run rootful podman"
  log "installing with apt-get: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

preflight() {
  if [ "$(id -u)" -ne 0 ]; then
    skip "not root: this script drives rootful podman"
  fi
  install_missing
  if [ -r /proc/sys/user/max_user_namespaces ] &&
    [ "$(cat /proc/sys/user/max_user_namespaces)" = 0 ]; then
    skip "user namespaces are disabled (user.max_user_namespaces = 0)"
  fi
  podman info >/dev/null 2>&1 || skip "podman info fails: $(podman info 2>&1 | tail -1)"
}

tmp="$(mktemp -d /var/tmp/reach-e2e.XXXXXX)"
project="reache2e$$"
sock="$tmp/podman.sock"
service_pid=""
driver_pid=""
compose() { docker-compose -p "$project" -f "$root/docker/compose.yaml" "$@"; }

cleanup() {
  local rc=$?
  set +e
  [ -n "$driver_pid" ] && kill "$driver_pid" 2>/dev/null && wait "$driver_pid" 2>/dev/null
  if [ -S "$sock" ]; then
    compose down --remove-orphans --timeout 10 >/dev/null 2>&1
  fi
  [ -n "$service_pid" ] && kill "$service_pid" 2>/dev/null && wait "$service_pid" 2>/dev/null
  if [ "$keep" = 1 ]; then log "kept $tmp"; else rm -rf "$tmp"; fi
  exit "$rc"
}
trap cleanup EXIT

# Both images from one copy of the sources, so that edits made while the (long) build runs
# cannot give the server and the agent different trees.
snapshot_context() {
  local ctx="$tmp/context"
  mkdir -p "$ctx"
  (cd "$root" && cp -a .dockerignore CMakeLists.txt scripts proto common sim_server tools nn vision \
    rl_client robots docker "$ctx/")
  echo "$ctx"
}

build_images() {
  "$root/docker/make-base-image.sh" debian:bookworm-slim
  podman run --rm debian:bookworm-slim true 2>"$tmp/run-check.log" ||
    skip "podman cannot start a container: $(tail -1 "$tmp/run-check.log")"
  local t0 ctx
  t0=$(date +%s)
  ctx="$(snapshot_context)"
  for target in server agent; do
    log "building reach-$target (podman build --format docker: keeps HEALTHCHECK)"
    nice -n 19 podman build --format docker -f "$ctx/docker/Dockerfile" --target "$target" \
      -t "reach-$target:latest" "$ctx" >"$tmp/build-$target.log" 2>&1 ||
      { tail -30 "$tmp/build-$target.log"; fail "podman build --target $target"; }
  done
  log "images built in $(($(date +%s) - t0)) s"
}

start_api() {
  podman system service --time=0 "unix://$sock" >"$tmp/podman-service.log" 2>&1 &
  service_pid=$!
  for _ in $(seq 50); do [ -S "$sock" ] && break; sleep 0.2; done
  [ -S "$sock" ] || fail "podman system service did not create $sock"
  export DOCKER_HOST="unix://$sock"
}

# podman schedules health checks with systemd timers; without systemd (containers, minimal
# VMs) none run and depends_on: service_healthy would wait forever, so run them here. Also
# samples the containers' CPU and memory (for the Kubernetes requests and limits).
drive_healthchecks() {
  while :; do
    for c in $(podman ps -q --filter "label=com.docker.compose.project=$project" \
      --filter "label=com.docker.compose.service=server"); do
      podman healthcheck run "$c" >/dev/null 2>&1 || true
    done
    # shellcheck disable=SC2046  # one argument per container id
    podman stats --no-stream --format '{{.Name}} {{.CPUPerc}} {{.MemUsage}}' \
      $(podman ps -q --filter "label=com.docker.compose.project=$project") \
      >>"$tmp/stats.log" 2>/dev/null || true
    sleep 1
  done
}

wait_trainer() {
  local id=""
  for _ in $(seq 300); do
    id="$(compose ps -q trainer 2>/dev/null || true)"
    [ -n "$id" ] && break
    sleep 1
  done
  [ -n "$id" ] || fail "the trainer container never started (servers unhealthy?)"
  podman wait "$id"
}

check_results() {
  local eval_json="$tmp/runs/default/eval/eval.json"
  [ -s "$eval_json" ] || fail "no $eval_json on the host"
  python3 - "$eval_json" <<'PY'
import json, sys
e = json.load(open(sys.argv[1]))
rates = " ".join(f"{s['threshold'] * 100:g}cm {s['success_rate']:.3f}" for s in e["success"])
print(f"eval.json: {e['episodes']} episodes, mean distance {e['mean_distance']:.4f} m "
      f"(median {e['median_distance']:.4f}), training {e['training_episodes']} episodes in "
      f"{e['training_wall_time_s']:.1f} s; success {rates}")
PY
}

# Every server passes its health check (reach-health-probe, the image's HEALTHCHECK), and the
# probe reports a closed port as a failed call (exit 2).
check_probe() {
  local c rc
  for c in $(podman ps -q --filter "label=com.docker.compose.project=$project" \
    --filter "label=com.docker.compose.service=server"); do
    podman healthcheck run "$c" >/dev/null || fail "health check of server container $c"
    rc=0
    podman exec "$c" reach-health-probe --addr 127.0.0.1:1 --timeout-ms 1000 >/dev/null 2>&1 ||
      rc=$?
    [ "$rc" = 2 ] || fail "reach-health-probe against a closed port exited $rc, expected 2"
    log "server $c: healthy (reach-health-probe); closed port: exit 2"
  done
}

# Peak memory and CPU per service from the samples.
print_usage() {
  [ -s "$tmp/stats.log" ] || return 0
  awk '{ split($1, n, "_"); svc = n[2]; mem = $3; unit = $3; gsub(/[0-9.]/, "", unit);
         gsub(/[^0-9.]/, "", mem); mem += 0;
         if (unit ~ /^[Gg]/) mem *= 1000; else if (unit ~ /^[kK]/) mem /= 1000;
         cpu = $2; gsub(/%/, "", cpu); cpu += 0;
         if (mem > m[svc]) m[svc] = mem; if (cpu > c[svc]) c[svc] = cpu }
       END { for (s in m) printf "podman-e2e: %s: peak sampled memory %.0f MB, CPU %.0f %% " \
               "(podman stats: average since the container started)\n", s, m[s], c[s] }' \
    "$tmp/stats.log" >&2
}

preflight
build_images
start_api
mkdir -p "$tmp/runs"
chown 10001:10001 "$tmp/runs"  # the trainer runs as the image's non-root user
export REACH_RUNS_DIR="$tmp/runs" REACH_EPISODES="$episodes"
drive_healthchecks &
driver_pid=$!
t0=$(date +%s)
log "compose up: $replicas server replicas, trainer with $episodes episodes"
compose up -d --no-build --scale "server=$replicas" >"$tmp/compose-up.log" 2>&1 ||
  { cat "$tmp/compose-up.log"; fail "docker-compose up"; }
rc="$(wait_trainer)"
compose logs --no-color trainer >"$tmp/trainer.log" 2>&1 || true
tail -25 "$tmp/trainer.log"
[ "$rc" = 0 ] || fail "trainer exited with $rc"
used=$(grep -o 'dns:///server:50051 resolves to [0-9]* servers' "$tmp/trainer.log" | head -1 |
  awk '{print $4}')
[ "${used:-0}" = "$replicas" ] || fail "trainer used ${used:-0} servers, expected $replicas"
check_probe
grep -q ' 0 updates' "$tmp/trainer.log" && log "note: no gradient updates (--episodes too few)"
log "stack ran in $(($(date +%s) - t0)) s"
check_results
print_usage
podman images --format '{{.Repository}}:{{.Tag}} {{.Size}}' | grep -E 'reach-|bookworm' >&2
log "PASSED in $(($(date +%s) - start)) s"
