# The landmesh image the Jobs run: Debian 12 with what scripts/install_deps.sh
# installs, built as scripts/build.sh builds (Release, without tests).
#   docker build -f deploy/kubernetes/Dockerfile -t landmesh:latest .
FROM debian:12
COPY . /src/landmesh
RUN bash /src/landmesh/scripts/install_deps.sh \
 && BUILD_DIR=/tmp/landmesh-build bash /src/landmesh/scripts/build.sh -DLANDMESH_BUILD_TESTS=OFF -DLANDMESH_BUILD_BENCH=OFF \
 && install -m 755 /tmp/landmesh-build/landmesh /usr/local/bin/landmesh \
 && rm -rf /tmp/landmesh-build
