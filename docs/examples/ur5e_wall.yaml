# The ur5e running lab_ur5e_wall.yaml, a file written for a smaller arm: its wall (0.2 m in front of the base) is
# moved 0.3 m out, 0.1 m to the left and 0.1 m down, into the ur5e's workspace.
robot: ur5e
run:
  offset: [0.3, 0.1, -0.1]   # [m], added to every point of the file
