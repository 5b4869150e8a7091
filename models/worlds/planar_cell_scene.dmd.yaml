# Szewczyk's planar cell (shorthand `model_set: planar_cell`): the two 2-link arms (their SDFs
# weld their bases to the world, arm1 at y = -0.45 m and arm2 at y = +0.45 m) and the contact
# task's wall. Drake model directives; the object (on a PlanarJoint), the fingertip grasps and
# the start pose (two-link inverse kinematics) are the cell's code (drake_coop.plant.planar_cell).
# A controller's model of one arm is this file with that arm's add_model only.
directives:
- add_model:
    name: arm1
    file: package://drake_coop/planar_cell/arm1.sdf
- add_model:
    name: arm2
    file: package://drake_coop/planar_cell/arm2.sdf
- add_model:
    name: wall
    file: package://drake_coop/planar_cell/wall.sdf
