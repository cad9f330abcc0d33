# Reach images, one Dockerfile with three final targets (build from the repository root):
#   podman build --format docker -f docker/Dockerfile --target server -t reach-server .
#   podman build --format docker -f docker/Dockerfile --target agent  -t reach-agent  .
#   podman build --format docker -f docker/Dockerfile --target web    -t reach-web    .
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
# Each image's shared libraries, as the loader resolves them (docker/collect-libs.sh).
COPY docker/collect-libs.sh /src/docker/collect-libs.sh
RUN /src/docker/collect-libs.sh /opt/libs/server /src/build/bin/reach-server \
      /src/build/bin/reach-health-probe \
 && /src/docker/collect-libs.sh /opt/libs/agent /src/build/bin/reach-agent

# ---- web-build: reach-web on top of the build ----
FROM build AS web-build
COPY web/CMakeLists.txt /src/web/CMakeLists.txt
COPY web/include /src/web/include
COPY web/src /src/web/src
RUN cmake -S /src -B /src/build && cmake --build /src/build -j "${JOBS}" --target reach-web \
 && strip /src/build/bin/reach-web
RUN /src/docker/collect-libs.sh /opt/libs/web /src/build/bin/reach-web /src/build/bin/reach-agent

# ---- runtime: the base, the unprivileged user and the loader's path to the libraries ----
FROM ${BASE} AS runtime
RUN echo /usr/local/lib/reach > /etc/ld.so.conf.d/reach.conf \
 && useradd --system --uid 10001 --user-group --home-dir /nonexistent --no-create-home \
      --shell /usr/sbin/nologin reach

# ---- server: reach-server (+ reach-health-probe, the health check) ----
# Camera frames come from the CPU rasteriser (--renderer auto finds no EGL driver here): no
# Mesa, no LLVM. A derived image that installs an EGL driver (libegl-mesa0 libgl1-mesa-dri,
# or a GPU's) renders with OpenGL instead.
FROM runtime AS server
COPY --from=build /opt/libs/server /usr/local/lib/reach
RUN ldconfig
ENV REACH_ROBOTS_DIR=/opt/reach/robots
COPY --from=build /src/robots /opt/reach/robots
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
FROM runtime AS agent
COPY --from=build /opt/libs/agent /usr/local/lib/reach
RUN ldconfig
COPY --from=build /src/build/bin/reach-agent /usr/local/bin/
COPY --from=build /src/rl_client/experiments /opt/reach/experiments
COPY docker/reach-train.sh /usr/local/bin/reach-train
USER 10001:10001
WORKDIR /runs
ENTRYPOINT ["reach-train"]

# ---- web: reach-web (the browser front end) and the reach-agent it starts for the page ----
# Listens on all the container's addresses, so it needs a token (REACH_TOKEN); publish the
# port on the host's loopback only (docker/compose.yaml does).
FROM runtime AS web
COPY --from=web-build /opt/libs/web /usr/local/lib/reach
RUN ldconfig
COPY --from=web-build /src/build/bin/reach-web /src/build/bin/reach-agent /usr/local/bin/
# The page and its three libraries as scripts/setup-web.sh installed them from the lockfile on
# the host (run it first; npm in the image would need the host's registry access and CAs).
COPY web/static /opt/reach/web/static
COPY web/node_modules/three /opt/reach/web/node_modules/three
COPY web/node_modules/urdf-loader /opt/reach/web/node_modules/urdf-loader
COPY web/node_modules/uplot /opt/reach/web/node_modules/uplot
COPY --from=web-build /src/robots /opt/reach/robots
COPY --from=web-build /src/rl_client/experiments /opt/reach/rl_client/experiments
USER 10001:10001
WORKDIR /runs
EXPOSE 8080
ENTRYPOINT ["reach-web", "--source-root", "/opt/reach", "--runs", "/runs"]
CMD ["--listen", "0.0.0.0:8080", "--allow-remote", "--insecure", "--server", "server:50051"]
