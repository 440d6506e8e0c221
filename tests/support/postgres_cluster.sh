#!/usr/bin/env bash
# A throwaway PostgreSQL 15 + PostGIS cluster for tests and by hand:
#   postgres_cluster.sh start DIR   initdb in DIR/data, the server listening on a Unix
#                                   socket in DIR only (no TCP port to collide with),
#                                   a template database locus_template holding PostGIS;
#                                   prints the URI of its "postgres" database (also in DIR/uri)
#   postgres_cluster.sh stop DIR    stops the server and removes DIR
#   postgres_cluster.sh halt DIR    stops the server (pg_ctl -m fast: every session is cut),
#                                   keeping DIR: the database unreachable, as in an outage
#   postgres_cluster.sh resume DIR  starts a halted server again on the same socket (if it runs,
#                                   nothing)
# As root (CI), initdb and postgres refuse to run: they run as the "postgres" user
# the Debian packages create (or "nobody"), which then owns DIR. Durability settings
# are off (fsync): the cluster outlives no machine crash, and tests kill servers, not
# the machine. LOCUS_PG_BIN overrides the server's bin directory.
set -euo pipefail

usage() {
  echo "usage: $0 start|stop DIR" >&2
  exit 2
}
[ $# -eq 2 ] || usage
action=$1
dir=$2
bin=${LOCUS_PG_BIN:-/usr/lib/postgresql/15/bin}

owner=""
if [ "$(id -u)" -eq 0 ]; then
  if id postgres > /dev/null 2>&1; then owner=postgres; else owner=nobody; fi
fi
as_owner() {
  if [ -n "$owner" ]; then runuser -u "$owner" -- "$@"; else "$@"; fi
}

run_server() {
  as_owner "$bin/pg_ctl" -D "$dir/data" -l "$dir/server.log" -w -t 60 \
    -o "-k $dir -c listen_addresses= -c fsync=off -c full_page_writes=off -c max_connections=200 -c shared_buffers=32MB" \
    start > /dev/null || { cat "$dir/server.log" >&2; exit 1; }
}

start() {
  [ -x "$bin/initdb" ] || {
    echo "$0: no $bin/initdb: install postgresql-15 (deploy/install_deps.sh)" >&2
    exit 1
  }
  mkdir -p "$dir"
  dir=$(cd "$dir" && pwd)
  # A cluster left by an interrupted run goes first.
  [ ! -d "$dir/data" ] || stop
  mkdir -p "$dir"
  # The socket path (DIR/.s.PGSQL.5432) must fit sockaddr_un (107 bytes).
  if [ ${#dir} -gt 90 ]; then
    echo "$0: $dir: longer than 90 characters, too long for the server's socket" >&2
    exit 1
  fi
  [ -z "$owner" ] || chown "$owner" "$dir"
  as_owner "$bin/initdb" -D "$dir/data" -U locus -A trust -E UTF8 --no-sync > "$dir/initdb.log" ||
    { cat "$dir/initdb.log" >&2; exit 1; }
  run_server
  local psql=("$bin/psql" -X -q -v ON_ERROR_STOP=1 -h "$dir" -U locus)
  "${psql[@]}" -d postgres -c "CREATE DATABASE locus_template"
  "${psql[@]}" -d locus_template -c "CREATE EXTENSION postgis"
  "${psql[@]}" -d postgres -c "ALTER DATABASE locus_template WITH IS_TEMPLATE true ALLOW_CONNECTIONS false"
  echo "postgresql://locus@/postgres?host=$dir" > "$dir/uri"
  cat "$dir/uri"
}

stop() {
  [ -d "$dir/data" ] && as_owner "$bin/pg_ctl" -D "$dir/data" -m immediate -w stop > /dev/null || true
  rm -rf "$dir"
}

halt() {
  as_owner "$bin/pg_ctl" -D "$dir/data" -m fast -w -t 60 stop > /dev/null
}

case "$action" in
  start) start ;;
  stop) stop ;;
  halt) halt ;;
  resume)
    dir=$(cd "$dir" && pwd)
    as_owner "$bin/pg_ctl" -D "$dir/data" status > /dev/null || run_server
    ;;
  *) usage ;;
esac
