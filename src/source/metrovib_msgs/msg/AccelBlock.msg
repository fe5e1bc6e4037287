# metrovib_msgs/msg/AccelBlock: block of uniformly sampled 3-axis acceleration
builtin_interfaces/Time stamp        # acquisition time of sample 0 (UTC, sensor/DAQ clock)
string sensor_id                     # stable id, e.g. "site1/pier3/acc1"
string frame_id                      # mounting frame name
float64 sample_rate_hz               # nominal rate (1000..10000)
uint64 first_sample_index            # running sample counter since DAQ start -> gap/overlap detection
string unit                          # "m/s^2" (SI, REP 103); or "g" or "mm/s^2"
geometry_msgs/Quaternion orientation # rotation sensor axes -> structure frame (x,y,z,w)
float32[] x                          # equal lengths (an absent axis is empty); block length N = len(x)
float32[] y
float32[] z
uint32 flags                         # bit0 overload/clipping, bit1 clock not synced, bit2 sensor self-test fail, bit3 irregular sampling
