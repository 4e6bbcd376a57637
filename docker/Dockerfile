# Multi-stage image: build on Debian bookworm with the same scripts the README and CI use, run on bookworm-slim.
FROM debian:bookworm AS build
WORKDIR /src
COPY . .
RUN bash scripts/install-deps.sh && bash scripts/build.sh -DUNFOLD_BUILD_TESTS=OFF

FROM debian:bookworm-slim
# The shared libraries the three executables load (ldd, then dpkg -S; Draco, tinygltf and CHOLMOD are linked
# in statically), OpenBLAS for the BLAS and LAPACK that core/param/lazy_blas.cpp opens on first use, and
# curl for the health check.
RUN apt-get update -qq \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      libcpp-httplib0.11 libhiredis0.14 libmetis5 libgomp1 libopenblas0-pthread libssl3 zlib1g libbrotli1 libstdc++6 curl ca-certificates \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --create-home --home-dir /var/lib/unfold unfold
COPY --from=build /src/build/server/unfold-server /src/build/client/unfold /src/build/client/unfold-submit \
  /usr/local/bin/
USER unfold
WORKDIR /var/lib/unfold
# CHOLMOD may start OpenMP threads inside large factorizations; the server's workers are the parallelism.
ENV OMP_NUM_THREADS=1
EXPOSE 8080
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
  CMD curl -fsS http://127.0.0.1:8080/healthz || exit 1
ENTRYPOINT ["unfold-server", "--host", "0.0.0.0", "--port", "8080", "--data-dir", "/var/lib/unfold/data"]
