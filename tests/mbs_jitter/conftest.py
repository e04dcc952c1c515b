import sys
from pathlib import Path

# the tests' shared factories (helpers_models.py) live beside the tests
sys.path.insert(0, str(Path(__file__).parent))
