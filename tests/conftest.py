import sys
from pathlib import Path

# shared test helpers (api_docs.py) live beside the test packages
sys.path.insert(0, str(Path(__file__).parent))
