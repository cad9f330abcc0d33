#!/bin/sh
# Entrypoint of the agent image: trains one experiment against reach-server replicas.
#
# reach-agent keeps each training session on the server that created it, so it needs one
# server per replica: gRPC's own resolution of one name with many A records would put every
# session on a single replica (pick_first). Each entry of REACH_SERVERS (a compose service
# name, a Kubernetes headless Service) is passed as --server dns:///HOST:PORT: reach-agent
# resolves it into one server per address, and again when it recovers from a lost replica,
# so replacements and added replicas take over moved sessions. This script only waits until
# the name lists REACH_MIN_SERVERS addresses, so that the first sessions spread over all.
#
# Environment (all optional):
#   REACH_SERVERS      HOST:PORT or dns:///HOST:PORT list, comma or space separated
#                      (default dns:///server:50051)
#   REACH_MIN_SERVERS  wait until the names resolve to at least this many addresses (default 1)
#   REACH_WAIT_S       how long to wait for them (default 120)
#   REACH_CONFIG       experiment YAML (default /opt/reach/experiments/default.yaml)
#   REACH_OUT          run directory (default /runs/<config name>)
#   REACH_EPISODES     total training episodes (--episodes); empty: the config's
#   REACH_SEED         training seed (--seed); empty: the config's
#   REACH_SET          space separated key.path=value overrides (--set each)
#   REACH_RESUME       auto (default): --resume when REACH_OUT has a checkpoint; no: never
# Arguments are passed on to `reach-agent train` after the ones above.
set -eu

servers="$(echo "${REACH_SERVERS:-dns:///server:50051}" | tr ',' ' ')"
min_servers="${REACH_MIN_SERVERS:-1}"
wait_s="${REACH_WAIT_S:-120}"
config="${REACH_CONFIG:-/opt/reach/experiments/default.yaml}"
name="$(basename "$config" .yaml)"
out="${REACH_OUT:-/runs/$name}"

log() { echo "reach-train: $*" >&2; }

# One address per line, "ADDRESS:PORT" (IPv6 in brackets), the rule reach-agent applies:
# IPv4 when a name has A records (a dual-stack replica counts once), else IPv6.
resolve() {
  for target in $servers; do
    target="${target#dns:///}"
    host="${target%:*}"
    host="${host#[}"
    host="${host%]}"
    port="${target##*:}"
    found="$(getent ahostsv4 "$host" || true)"
    [ -n "$found" ] || found="$(getent ahostsv6 "$host" || true)"
    printf '%s\n' "$found" | awk -v port="$port" '
      $2 == "STREAM" { if (index($1, ":")) print "[" $1 "]:" port; else print $1 ":" port }'
  done | sort -u
}

args=""
for target in $servers; do
  hostport="${target#dns:///}"
  host="${hostport%:*}"
  port="${hostport##*:}"
  case "$port" in '' | *[!0-9]*) host="" ;; esac
  case "$host" in
    '' | */* | "$hostport") log "REACH_SERVERS entry '$target' is not HOST:PORT"; exit 2 ;;
  esac
  args="$args --server dns:///$hostport"
done

deadline=$(($(date +%s) + wait_s))
while :; do
  addresses="$(resolve)"
  count=$(printf '%s\n' "$addresses" | grep -c . || true)
  [ "$count" -ge "$min_servers" ] && break
  if [ "$(date +%s)" -ge "$deadline" ]; then
    log "only $count of $min_servers servers resolved from '$servers' after ${wait_s} s"
    exit 1
  fi
  sleep 1
done
log "$count servers: $(printf '%s\n' "$addresses" | tr '\n' ' ')(reach-agent resolves again)"
if [ "${REACH_RESUME:-auto}" = auto ] && [ -d "$out/checkpoint" ]; then
  log "resuming from $out/checkpoint"
  args="$args --resume"
fi
[ -n "${REACH_EPISODES:-}" ] && args="$args --episodes $REACH_EPISODES"
[ -n "${REACH_SEED:-}" ] && args="$args --seed $REACH_SEED"
for s in ${REACH_SET:-}; do args="$args --set $s"; done

# Word splitting of $args is intended: its parts are names, numbers and key=value.
# shellcheck disable=SC2086
exec reach-agent train --config "$config" --out "$out" $args "$@"
