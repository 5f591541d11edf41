# rosdep keys fb's package.xml files use that rosdistro's rosdep/python.yaml does not define
# (checked against ros/rosdistro as of 2026-08-22). Every other key fb uses is rosdistro's.
# Use it on a full ROS 2 install (README: "On a full ROS 2 install"):
#   echo "yaml file://$PWD/rosdep/fb.yaml" | sudo tee /etc/ros/rosdep/sources.list.d/50-fb.list
#   rosdep update && rosdep install --from-paths src --ignore-src -y
python3-dask:
  debian: [python3-dask]
  ubuntu: [python3-dask]
  fedora: [python3-dask]
  '*':
    pip:
      packages: [dask]
python3-distributed:
  debian: [python3-distributed]
  ubuntu: [python3-distributed]
  fedora: [python3-distributed]
  '*':
    pip:
      packages: [distributed]
python3-foxglove-sdk-pip:
  '*':
    pip:
      packages: [foxglove-sdk]
python3-pymoo-pip:
  '*':
    pip:
      packages: [pymoo]
