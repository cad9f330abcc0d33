#!/usr/bin/env bash
# Makes a local debian:bookworm-slim image with debootstrap, for machines that reach Debian's
# package mirror but no image registry. Trimmed like the official slim image (no docs, man
# pages or locales; no apt caches) so the Dockerfile's FROM line is the same either way.
# Usage: docker/make-base-image.sh [TAG]   (default debian:bookworm-slim; needs root, podman)
# REACH_BASE_WORKDIR: where the root file system is assembled (default /var/tmp/reach-base).
set -euo pipefail
tag="${1:-debian:bookworm-slim}"
work="${REACH_BASE_WORKDIR:-/var/tmp/reach-base}"
mirror="${REACH_DEBIAN_MIRROR:-http://deb.debian.org/debian}"

if podman image exists "$tag"; then
  echo "make-base-image: $tag already present"
  exit 0
fi
rootfs="$work/rootfs"
rm -rf "$rootfs"
mkdir -p "$work"
echo "make-base-image: debootstrap --variant=minbase bookworm from $mirror"
nice -n 19 debootstrap --variant=minbase bookworm "$rootfs" "$mirror" >"$work/debootstrap.log" 2>&1 ||
  { tail -20 "$work/debootstrap.log"; exit 1; }

# The official image's sources: main, updates and security.
cat >"$rootfs/etc/apt/sources.list" <<SOURCES
deb $mirror bookworm main
deb $mirror bookworm-updates main
deb http://deb.debian.org/debian-security bookworm-security main
SOURCES
# Keep later package installs slim too (what the official slim image configures).
cat >"$rootfs/etc/dpkg/dpkg.cfg.d/slim" <<'DPKG'
path-exclude /usr/share/doc/*
path-include /usr/share/doc/*/copyright
path-exclude /usr/share/man/*
path-exclude /usr/share/info/*
path-exclude /usr/share/locale/*
path-include /usr/share/locale/locale.alias
DPKG
cat >"$rootfs/etc/apt/apt.conf.d/docker-clean" <<'APT'
DPkg::Post-Invoke { "rm -f /var/cache/apt/archives/*.deb /var/cache/apt/*.bin || true"; };
Dir::Cache::pkgcache "";
Dir::Cache::srcpkgcache "";
Acquire::Languages "none";
APT
find "$rootfs/usr/share/doc" -mindepth 1 -not -name copyright -not -type d -delete
rm -rf "$rootfs"/usr/share/man/* "$rootfs"/usr/share/info/* "$rootfs"/var/lib/apt/lists/* \
  "$rootfs"/var/cache/apt/* "$rootfs"/var/log/*.log
find "$rootfs/usr/share/locale" -mindepth 1 -maxdepth 1 -not -name locale.alias -exec rm -rf {} +

tar -C "$rootfs" -c . | podman import --change 'CMD ["bash"]' - "$tag"
rm -rf "$rootfs"
echo "make-base-image: imported $tag ($(podman image inspect --format '{{.Size}}' "$tag") bytes)"
