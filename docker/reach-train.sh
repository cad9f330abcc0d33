#!/bin/sh
# Entrypoint of the agent image: trains one experiment against reach-server replicas.
#
# reach-agent keeps each training session on the server that created it, so it needs one
# --server per replica: gRPC's own resolution of one name with many A records would put
# every session on a single replica (pick_first). This script resolves each HOST:PORT of
# REACH_SERVERS (a compose service name, a Kubernetes headless service) into its addresses
# and passes one --server per address.
#
# Environment (all optional):
#   REACH_SERVERS      HOST:PORT list, comma or space separated (default server:50051)
#   REACH_MIN_SERVERS  wait until at least this many addresses resolve (default 1)
#   REACH_WAIT_S       how long to wait for them (default 120)
#   REACH_CONFIG       experiment YAML (default /opt/reach/experiments/default.yaml)
#   REACH_OUT          run directory (default /runs/<config name>)
#   REACH_EPISODES     total training episodes (--episodes); empty: the config's
#   REACH_SEED         training seed (--seed); empty: the config's
#   REACH_SET          space separated key.path=value overrides (--set each)
#   REACH_RESUME       auto (default): --resume when REACH_OUT has a checkpoint; no: never
# Arguments are passed on to `reach-agent train` after the ones above.
set -eu

servers="${REACH_SERVERS:-server:50051}"
min_servers="${REACH_MIN_SERVERS:-1}"
wait_s="${REACH_WAIT_S:-120}"
config="${REACH_CONFIG:-/opt/reach/experiments/default.yaml}"
name="$(basename "$config" .yaml)"
out="${REACH_OUT:-/runs/$name}"

log() { echo "reach-train: $*" >&2; }

# One address per line, "ADDRESS:PORT" (IPv6 in brackets), sorted so that the same replica
# set gives the same session placement. IPv4 first: a dual-stack replica would otherwise
# count twice; IPv6 only for names without A records.
resolve() {
  for target in $(echo "$servers" | tr ',' ' '); do
    host="${target%:*}"
    port="${target##*:}"
    found="$(getent ahostsv4 "$host" || true)"
    [ -n "$found" ] || found="$(getent ahostsv6 "$host" || true)"
    printf '%s\n' "$found" | awk -v port="$port" '
      $2 == "STREAM" { if (index($1, ":")) print "[" $1 "]:" port; else print $1 ":" port }'
  done | sort -u
}

for target in $(echo "$servers" | tr ',' ' '); do
  case "$target" in
    *?:[0-9]*) ;;
    *) log "REACH_SERVERS entry '$target' is not HOST:PORT"; exit 2 ;;
  esac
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
log "$count servers: $(printf '%s\n' "$addresses" | tr '\n' ' ')"

args=""
for a in $addresses; do args="$args --server $a"; done
if [ "${REACH_RESUME:-auto}" = auto ] && [ -d "$out/checkpoint" ]; then
  log "resuming from $out/checkpoint"
  args="$args --resume"
fi
[ -n "${REACH_EPISODES:-}" ] && args="$args --episodes $REACH_EPISODES"
[ -n "${REACH_SEED:-}" ] && args="$args --seed $REACH_SEED"
for s in ${REACH_SET:-}; do args="$args --set $s"; done

# Word splitting of $args is intended: its parts are addresses, numbers and key=value.
# shellcheck disable=SC2086
exec reach-agent train --config "$config" --out "$out" $args "$@"
