# Server + bridge on the simulator + console, one image (deploy/container/Dockerfile):
#   docker compose -f deploy/compose.yaml up --build
# leaves out/map.png and out/map.json (the console's last map of the walk) in
# deploy/out. The three share a private network of their own, which is the
# trusted network --insecure_listen_anywhere asks for; do not publish the
# port beyond the host without TLS and tokens (deploy/README.md).
name: locus

services:
  server:
    build:
      context: ..
      dockerfile: deploy/container/Dockerfile
    image: locus:0.1.0
    command: [locus-server, --listen, "0.0.0.0:50051", --store, "rocksdb:/var/lib/locus/store",
              --insecure_listen_anywhere, --cache_mb, "128"]
    volumes:
      - store:/var/lib/locus
    ports:
      - "127.0.0.1:50051:50051"
    healthcheck:
      # Answers once the server serves (GetStats over gRPC).
      test: [CMD, locus-console, stats, --server, "127.0.0.1:50051", --interval_s, "0"]
      interval: 5s
      timeout: 5s
      retries: 12
    stop_grace_period: 30s
    restart: on-failure

  bridge:
    image: locus:0.1.0
    command: [locus-bridge, --server, "server:50051", --source, sim, --scenario, obstacle-course,
              --steps, "40", --noise_m, "0.02", --rate_hz, "2", --source_id, sim-rover]
    depends_on:
      server:
        condition: service_healthy
    restart: on-failure

  console:
    image: locus:0.1.0
    # Watches the walk's region: a fresh map each time a new frame sees it.
    command: [locus-console, watch, --server, "server:50051", --frame, world,
              --polygon, "0,-4;12,-4;12,4;0,4", --resolution, "0.05", --count, "10",
              --png, /out/map.png, --json, /out/map.json]
    user: "0:0"
    volumes:
      - ./out:/out
    depends_on:
      server:
        condition: service_healthy

volumes:
  store:
