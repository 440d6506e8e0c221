# Locus in a container, Debian 12 on both stages: the first builds the tree
# and its Debian packages (cmake/LocusPackaging.cmake), the second installs
# the `locus` package alone on debian:12-slim, so the image carries the
# programs and the shared libraries they link, no compiler and no headers.
#
#   docker build -f deploy/container/Dockerfile -t locus:0.1.0 .
#   docker run -v locus-store:/var/lib/locus -p 50051:50051 locus:0.1.0 \
#       locus-server --listen 0.0.0.0:50051 --store rocksdb:/var/lib/locus/store \
#       --tls_cert ... --tls_key ... --token_file ...
#
# deploy/compose.yaml runs it as server + bridge on the simulator + console.

FROM debian:12 AS build
WORKDIR /src
COPY deploy/install_deps.sh deploy/install_deps.sh
RUN deploy/install_deps.sh && rm -rf /var/lib/apt/lists/*
COPY . .
RUN cmake -S . -B /build -DCMAKE_BUILD_TYPE=Release -DLOCUS_BUILD_TESTS=OFF \
 && cmake --build /build -j"$(nproc)" \
 && cd /build && cpack -G DEB

FROM debian:12-slim
COPY --from=build /build/locus_*.deb /tmp/
RUN apt-get update \
 && apt-get install -y --no-install-recommends /tmp/locus_*.deb \
 && rm -rf /var/lib/apt/lists/* /tmp/locus_*.deb \
 && useradd --system --uid 10001 --home-dir /var/lib/locus --shell /usr/sbin/nologin locus \
 && install -d -o locus -g locus -m 0750 /var/lib/locus
USER 10001:10001
WORKDIR /var/lib/locus
VOLUME ["/var/lib/locus"]
EXPOSE 50051
# Loopback only unless told otherwise: beyond it the server wants TLS and
# tokens (or --insecure_listen_anywhere on a network that is trusted).
CMD ["locus-server", "--listen", "127.0.0.1:50051", "--store", "rocksdb:/var/lib/locus/store"]
