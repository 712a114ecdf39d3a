#!/usr/bin/env bash
# The PostgreSQL server the store suite and the multi-instance tests use
# (tests/common/postgres.rs): the machine's cluster on 127.0.0.1:5432, trust
# authentication from loopback, database `test`. Installed if missing,
# started if not running. Run by .ci/run, which then exports
# SWAYID_TEST_POSTGRES for the tests.
set -euo pipefail
if ! [ -d /etc/postgresql ] || [ -z "$(ls /etc/postgresql)" ]; then
  apt-get update
  DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends postgresql
fi
version=$(ls /etc/postgresql | sort -V | tail -n 1)
if ! pg_isready -q -h 127.0.0.1 -p 5432; then
  pg_ctlcluster --skip-systemctl-redirect "$version" main start
fi
for _ in $(seq 1 30); do
  pg_isready -q -h 127.0.0.1 -p 5432 && break
  sleep 1
done
url=postgres://postgres@127.0.0.1:5432/test
if ! psql "$url" -Atqc 'SELECT 1' >/dev/null 2>&1; then
  # A fresh cluster: loopback trusted, database `test` created.
  hba=/etc/postgresql/$version/main/pg_hba.conf
  if ! grep -q '^host all postgres 127.0.0.1/32 trust' "$hba"; then
    sed -i '1i host all postgres 127.0.0.1/32 trust' "$hba"
    pg_ctlcluster --skip-systemctl-redirect "$version" main reload
  fi
  su postgres -c "psql -Atqc \"SELECT 1 FROM pg_database WHERE datname = 'test'\"" | grep -q 1 \
    || su postgres -c 'createdb test'
fi
psql "$url" -Atqc 'SELECT 1' >/dev/null
