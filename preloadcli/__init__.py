"""preloadcli: preloaded-spring backlash prevention for 3-PRR planar parallel robots.

Implements W. Wei and N. Simaan, "Design of Planar Parallel Robots With Preloaded Flexures for
Guaranteed Backlash Prevention", ASME J. Mechanisms Robotics 2(1), 011012, 2010.
"""

__version__ = "0.1.0"
