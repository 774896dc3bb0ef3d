"""``python -m etg_drake.plant.sdf`` regenerates models/youbot.sdf."""

from etg_drake.plant.sdf.render import write_default_sdf

if __name__ == "__main__":
    print(write_default_sdf())
