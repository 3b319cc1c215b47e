# A flight school's SpinPhase server:      docker compose up
# with analyses on a Dask cluster:          docker compose --profile dask up
#
# The app's port is published on the host's loopback only: put a TLS reverse proxy in front
# to reach it from elsewhere (README, "Deployment"). The data folder (database, media,
# results) is the named volume `spinphase-data`; Dask workers mount the same volume, so
# videos reach them by path and results come back into the same store.

name: spinphase

x-image: &image
  build: .
  image: spinphase:latest

services:
  app:
    <<: *image
    restart: unless-stopped
    ports:
      - "127.0.0.1:${SPINPHASE_PORT:-8000}:8000"
    volumes:
      - spinphase-data:/data
    environment:
      SPINPHASE_MAX_UPLOAD_BYTES: "${SPINPHASE_MAX_UPLOAD_BYTES:-4294967296}"
      # The first admin's password on a fresh volume; empty: a random one, printed once in
      # `docker compose logs app`.
      SPINPHASE_ADMIN_PASSWORD: "${SPINPHASE_ADMIN_PASSWORD:-}"
      # With the dask profile the app sends analyses there; without it the name does not
      # resolve and the app logs that analyses run in its own container's processes.
      SPINPHASE_DASK_SCHEDULER: "${SPINPHASE_DASK_SCHEDULER:-tcp://dask-scheduler:8786}"
      # The TLS proxy in front reaches the app through Docker's network, not from 127.0.0.1:
      # believe its X-Forwarded-For/-Proto (only the host's loopback reaches the port), and
      # mark session cookies Secure whatever it forwards.
      SPINPHASE_FORWARDED_ALLOW_IPS: "${SPINPHASE_FORWARDED_ALLOW_IPS:-*}"
      SPINPHASE_SECURE_COOKIES: "${SPINPHASE_SECURE_COOKIES:-true}"
    depends_on:
      dask-scheduler:
        condition: service_healthy
        required: false  # only when the dask profile is active

  dask-scheduler:
    <<: *image
    profiles: ["dask"]
    command: ["dask", "scheduler", "--host", "0.0.0.0", "--port", "8786", "--dashboard-address", ":8787"]
    ports:
      - "127.0.0.1:8787:8787"  # the scheduler's dashboard, loopback only
    healthcheck:
      test: ["CMD", "python", "-c", "import socket; socket.create_connection(('127.0.0.1', 8786), 3)"]
      interval: 10s
      timeout: 5s
      retries: 5

  dask-worker-1: &worker
    <<: *image
    profiles: ["dask"]
    command: ["dask", "worker", "tcp://dask-scheduler:8786", "--nthreads", "1", "--nworkers", "1", "--name", "worker-1"]
    volumes:
      - spinphase-data:/data
    depends_on:
      dask-scheduler:
        condition: service_healthy

  dask-worker-2:
    <<: *worker
    command: ["dask", "worker", "tcp://dask-scheduler:8786", "--nthreads", "1", "--nworkers", "1", "--name", "worker-2"]

volumes:
  spinphase-data:
