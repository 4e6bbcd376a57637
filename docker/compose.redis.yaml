# Two replicas sharing one job queue (Redis) and one data volume:
#   docker compose -f docker/compose.redis.yaml up --build
# Either port answers for any job; stop one replica (docker compose kill unfold-a) and the other finishes its jobs.
x-unfold: &unfold
  build:
    context: ..
    dockerfile: docker/Dockerfile
  environment:
    UNFOLD_REDIS: redis://redis:6379
  volumes:
    - unfold-data:/var/lib/unfold/data
  depends_on:
    - redis
  healthcheck:
    test: ["CMD", "curl", "-fsS", "http://127.0.0.1:8080/readyz"]
    interval: 10s
    timeout: 3s
    retries: 3
  restart: unless-stopped
services:
  redis:
    image: redis:7
    command: ["redis-server", "--appendonly", "yes"]
    volumes:
      - redis-data:/data
    restart: unless-stopped
  unfold-a:
    <<: *unfold
    ports:
      - "127.0.0.1:8081:8080"
  unfold-b:
    <<: *unfold
    ports:
      - "127.0.0.1:8082:8080"
volumes:
  unfold-data:
  redis-data:
