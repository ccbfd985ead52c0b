# An image with Tendril built (deploy/setup.sh) for deploy/docker-compose.yml.
# Build from the repository's root: docker build -f deploy/docker/Dockerfile .
FROM debian:12
RUN apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
      --no-install-recommends ca-certificates && rm -rf /var/lib/apt/lists/*
COPY . /opt/tendril
WORKDIR /opt/tendril
RUN rm -rf build && deploy/setup.sh && rm -rf /var/lib/apt/lists/*
ENV PATH=/opt/tendril/build/services/sim:/opt/tendril/build/services/executor:/opt/tendril/build/services/perception:/opt/tendril/build/services/planner:/opt/tendril/build/services/cli:$PATH
