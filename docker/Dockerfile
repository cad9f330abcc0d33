# Reach images, one Dockerfile with two final targets (build from the repository root):
#   podman build --format docker -f docker/Dockerfile --target server -t reach-server .
#   podman build --format docker -f docker/Dockerfile --target agent  -t reach-agent  .
# (docker build takes the same arguments without --format; see docs/containers.md.)
ARG BASE=debian:bookworm-slim

# ---- build: the README's own path (scripts/setup.sh -> install-deps.sh -> cmake) ----
FROM ${BASE} AS build
# Packages first, in a layer of their own: source edits do not reinstall them.
COPY scripts/install-deps.sh /src/scripts/install-deps.sh
RUN /src/scripts/install-deps.sh && rm -rf /var/lib/apt/lists/*
# Only what the three executables need, so edits to docs, tests or docker/ keep this cache.
COPY CMakeLists.txt /src/
COPY scripts /src/scripts
COPY proto /src/proto
COPY common /src/common
COPY sim_server /src/sim_server
COPY tools /src/tools
COPY nn /src/nn
COPY vision /src/vision
COPY rl_client /src/rl_client
COPY robots /src/robots
ARG JOBS=2
# Only the three executables the images ship; no tests or benchmarks (nor their packages'
# configure checks). REACH_ROBOTS_DIR at run time points the server at the copied robots/.
RUN REACH_JOBS="${JOBS}" \
    REACH_CMAKE_ARGS="-DREACH_BUILD_TESTS=OFF -DREACH_BUILD_BENCH=OFF" \
    /src/scripts/setup.sh /src/build reach-server reach-agent reach-health-probe \
 && strip /src/build/bin/reach-server /src/build/bin/reach-agent /src/build/bin/reach-health-probe
# The agent's shared libraries, as the loader resolves them (all but the C and C++ runtimes,
# which the base has). Packages would bring what the libraries' packages depend on beyond
# what they load: libopencv-core406 alone pulls Mesa and LLVM (libGLX's vendor), 200 MB that
# reach-agent never loads.
RUN mkdir -p /opt/agent-libs \
 && ldd /src/build/bin/reach-agent | awk '/=> \// {print $3}' \
    | grep -Ev '/(ld-linux|libc|libm|libpthread|libdl|librt|libstdc\+\+|libgcc_s)[.-]' \
    | xargs -r -I{} cp -L {} /opt/agent-libs/

# ---- runtime of the server: the libraries it loads (readelf -d NEEDED, mapped with dpkg -S) ----
FROM ${BASE} AS runtime
# gRPC + protobuf + abseil for the wire, yaml-cpp for configs, libpng for frames.
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      libgrpc++1.51 libgrpc29 libprotobuf32 libabsl20220623 libyaml-cpp0.7 libpng16-16 \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --uid 10001 --user-group --home-dir /nonexistent --no-create-home \
      --shell /usr/sbin/nologin reach
ENV REACH_ROBOTS_DIR=/opt/reach/robots
COPY --from=build /src/robots /opt/reach/robots

# ---- server: reach-server (+ reach-health-probe, the health check) ----
FROM runtime AS server
# libegl-mesa0 + libgl1-mesa-dri: Mesa's EGL/llvmpipe driver, so the Camera RPC renders
# without a GPU (llvmpipe needs LLVM: about 140 MB of the image).
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      libbullet3.24 liburdfdom-model3.0 libspdlog1.10 libfmt9 libegl1 libopengl0 \
      libegl-mesa0 libgl1-mesa-dri \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /src/build/bin/reach-server /src/build/bin/reach-health-probe /usr/local/bin/
USER 10001:10001
EXPOSE 50051
# grpc.health.v1 Check (service ""), the protocol Kubernetes' grpc probes use too; no token
# needed, no session taken. Exit 0 SERVING, non-zero otherwise (Docker and podman count
# every non-zero exit as a failed check). A server with --tls-cert needs --tls-ca here.
HEALTHCHECK --interval=5s --timeout=3s --start-period=10s --retries=3 \
  CMD ["reach-health-probe", "--addr", "127.0.0.1:50051", "--timeout-ms", "2000"]
ENTRYPOINT ["reach-server"]
CMD ["--listen", "0.0.0.0:50051", "--allow-remote", "--insecure", "--log-level", "info"]

# ---- agent: reach-agent, the experiment configs and the replica-expanding entrypoint ----
FROM ${BASE} AS agent
COPY --from=build /opt/agent-libs /usr/local/lib/reach
RUN echo /usr/local/lib/reach > /etc/ld.so.conf.d/reach.conf && ldconfig \
 && useradd --system --uid 10001 --user-group --home-dir /nonexistent --no-create-home \
      --shell /usr/sbin/nologin reach
COPY --from=build /src/build/bin/reach-agent /usr/local/bin/
COPY --from=build /src/rl_client/experiments /opt/reach/experiments
COPY docker/reach-train.sh /usr/local/bin/reach-train
USER 10001:10001
WORKDIR /runs
ENTRYPOINT ["reach-train"]
