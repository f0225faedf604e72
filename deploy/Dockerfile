# syntax=docker/dockerfile:1
#
# The demcal image: one binary, `demcal`, for the server and the workers alike.
#
# Build from the repository root (the context is the whole workspace):
#
#   docker build -f deploy/Dockerfile -t ghcr.io/demcal/demcal:latest .
#
# `deploy/Dockerfile.dockerignore` keeps `target/` and `.git/` out of the context. The cache
# mounts keep the cargo registry and the build folder between builds (BuildKit, the default
# builder of Docker 23 and later; Podman/Buildah understand them too).

# --- build -------------------------------------------------------------------------------------
# The workspace's rust-version is 1.89 (edition 2024).
FROM rust:1.89-bookworm AS build
WORKDIR /src
COPY . .
# --locked: exactly the versions of Cargo.lock. SQLite is compiled in (libsqlite3-sys, bundled)
# and TLS is rustls with the webpki roots, so the binary needs no OpenSSL and no libsqlite3.
RUN --mount=type=cache,target=/usr/local/cargo/registry \
    --mount=type=cache,target=/src/target \
    cargo build --release -p demcal-cli --locked \
    && install -m 0755 target/release/demcal /usr/local/bin/demcal

# --- runtime -----------------------------------------------------------------------------------
FROM debian:bookworm-slim
# ca-certificates: the system's roots, for tools run in the container (demcal itself carries the
# webpki roots compiled in, so an https:// server URL needs a certificate from a public CA).
# sqlite3: for online backups from inside the server's container
# (`sqlite3 /data/demcal.sqlite ".backup /data/demcal-backup.sqlite"`).
RUN apt-get update \
    && apt-get install -y --no-install-recommends ca-certificates sqlite3 \
    && rm -rf /var/lib/apt/lists/*
# A fixed, unprivileged uid/gid (the Kubernetes manifests use the same numbers).
RUN groupadd --system --gid 10001 demcal \
    && useradd --system --uid 10001 --gid demcal --home-dir /data --no-create-home --shell /usr/sbin/nologin demcal \
    && mkdir -p /data && chown demcal:demcal /data
COPY --from=build /usr/local/bin/demcal /usr/local/bin/demcal
USER 10001:10001
WORKDIR /data
EXPOSE 8080
ENTRYPOINT ["demcal"]
CMD ["--help"]
