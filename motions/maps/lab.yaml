# The lab: an 8 m x 8 m room with a table, a cabinet and a pillar (made by make_maps.py,
# which says where each is). ROS map_server's format.
image: lab.pgm             # the picture, relative to this file; its first row is the top
resolution: 0.05           # m per cell (pixel)
origin: [-3.0, -4.0, 0.0]    # x, y (m) of the picture's lower-left corner, and yaw (rad, 0)
occupied_thresh: 0.65      # p = (255 - pixel) / 255 above this: occupied
free_thresh: 0.196         # p below this: free; between the two: unknown
negate: 0                  # 1: p = pixel / 255 (white is occupied)
mode: trinary              # free, occupied or unknown (scale, raw: see grid.py)
