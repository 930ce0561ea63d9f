"""Send a PCD file's cloud to rummaged and print the plan.

    python plan_pcd.py --connect tcp/127.0.0.1:7447 --scene fridge shelf.pcd \
        --target-size 0.04,0.04,0.1 [--json]
"""

import argparse
import json
import sys
import time

import rummage_client as rc


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("file", help="the cloud (.pcd)")
    p.add_argument("--scene", default="python")
    p.add_argument("--connect", action="append", help="daemon endpoint, e.g. tcp/127.0.0.1:7447")
    p.add_argument("--target-size", default="0.04,0.04,0.1", help="x,y,z metres")
    p.add_argument("--target-samples", type=int, default=20000)
    p.add_argument("--placement-samples", type=int, default=50)
    p.add_argument("--max-horizon", type=int, default=3)
    p.add_argument("--json", action="store_true", help="print the reply as JSON")
    args = p.parse_args()

    cloud = rc.read_pcd(args.file)
    size = [float(v) for v in args.target_size.split(",")]
    client = rc.Client(args.connect)
    try:
        obs = rc.observation(cloud, time.time_ns() // 1_000_000)
        request = rc.plan_request(size, max_horizon=args.max_horizon, target_samples=args.target_samples,
                                  placement_samples=args.placement_samples, observe=obs)
        reply = client.plan(args.scene, request)
    except rc.RummageError as e:
        print(f"error: the daemon refused ({e.code.replace('_', ' ')}): {e.message}", file=sys.stderr)
        return 2
    except TimeoutError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    finally:
        client.close()
    if args.json:
        print(json.dumps(reply))
        return 0
    plan = reply["plan"]
    print(f"{reply['scene']} plan {reply['iteration']}: {plan['status']}, gain {plan['info_gain']:.3f}")
    for i, a in enumerate(plan["actions"]):
        print(f"{i}. {a['kind']} object {a['object']} with the {a['arm']} arm: "
              f"{a['from']['position'][:2]} -> {a['to']['position'][:2]}, reveals {a['gain']:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
