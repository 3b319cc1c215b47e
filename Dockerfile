# SpinPhase: Node builds the browser app, a slim Python image runs the server as a non-root
# user. The same image runs Dask workers (docker-compose.yml, profile "dask").

FROM node:20-bookworm-slim AS frontend
WORKDIR /src/frontend
COPY frontend/package.json frontend/package-lock.json ./
RUN npm ci --no-audit --no-fund
COPY frontend/ ./
RUN npm run build

FROM python:3.11-slim-bookworm AS app
ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    UV_PROJECT_ENVIRONMENT=/opt/venv \
    UV_PYTHON_DOWNLOADS=never \
    UV_COMPILE_BYTECODE=1 \
    PATH=/opt/venv/bin:$PATH
RUN pip install --no-cache-dir "uv==0.13.8"
WORKDIR /app
# Dependencies first (cached while only the code changes), from the lock, without dev tools.
COPY pyproject.toml uv.lock README.md ./
RUN uv sync --locked --no-dev --no-install-project
COPY pipeline/ pipeline/
COPY backend/ backend/
RUN uv sync --locked --no-dev
COPY --from=frontend /src/frontend/dist/ frontend/dist/
RUN useradd --create-home --uid 10001 spinphase && mkdir -p /data && chown spinphase /data
USER spinphase
VOLUME ["/data"]
EXPOSE 8000
HEALTHCHECK --interval=30s --timeout=5s --start-period=20s --retries=3 \
    CMD python -c "import urllib.request,sys; sys.exit(urllib.request.urlopen('http://127.0.0.1:8000/api/health', timeout=4).status != 200)"
# Inside the container the server listens on all its interfaces; the compose file publishes
# the port on the host's loopback only.
CMD ["spinphase", "serve", "--host", "0.0.0.0", "--port", "8000", "--data", "/data"]
