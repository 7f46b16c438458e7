#!/usr/bin/env python3
"""The module import graph of each crate (src/, the armlab crate; core/src/, armlab-core) and its cycles: an edge A -> B when A names B by a crate::, super::
or self:: path, or names its child module B by a relative path (`use child::X`, `pub use child::X`).
A path names the deepest module it reaches, its last segment included (`use crate::stats;` names
stats, not the crate root); a group `x::{a, b}` names what each of its items reaches. The library
only: main.rs and src/cli/ (the binary's modules) are left out. A module that imports a module
importing it is a cycle; so is a parent whose child imports it. In src/, the modules re-exported from
armlab-core (`crate::chain`, ...) are modules of another crate: leaves, since armlab-core cannot
import armlab. tests/import_cycles.rs checks the same."""
import re,os,sys,itertools
import pathlib
top=pathlib.Path(__file__).resolve().parent.parent
def core_modules():
    lib=open(top/'core'/'src'/'lib.rs').read()
    return re.findall(r'^pub mod (\w+);',lib,re.M)
def check(root, external):
  mods={m: None for m in external}
  for dp,dn,fn in os.walk(root):
      for f in fn:
          if not f.endswith('.rs'): continue
          p=os.path.join(dp,f); rel=os.path.relpath(p,root)[:-3]
          if rel=='main' or rel.startswith('cli/') or rel=='cli': continue
          parts=rel.split('/')
          if parts[-1]=='mod': parts=parts[:-1]
          if parts==['lib'] or parts==['main']: parts=[] if parts==['lib'] else ['<bin>']
          mods['::'.join(parts)]=p
  def resolve(path, cur):
      # path like crate::a::b::Item or super::x
      segs=path.split('::')
      if segs[0]=='crate' or segs[0]=='armlab': base=[]; segs=segs[1:]
      elif segs[0]=='super':
          base=cur.split('::')[:-1] if cur else []
          segs=segs[1:]
          while segs and segs[0]=='super': base=base[:-1]; segs=segs[1:]
      elif segs[0]=='self': base=cur.split('::') if cur else []; segs=segs[1:]
      else: return None
      best=None
      for k in range(len(segs),-1,-1):
          cand='::'.join(base+segs[:k])
          if cand in mods: best=cand; break
      return best
  edges=set()
  for m,p in mods.items():
      if p is None or m=='<bin>' or m.startswith('<bin>'): continue
      txt=open(p).read()
      txt=re.sub(r'//[^\n]*','',txt)
      # strip test modules
      cut=txt.find('#[cfg(test)]')
      if cut>=0: txt=txt[:cut]
      for mt in re.finditer(r'(?<!pub\()\b((?:crate|super|self)(?:::(?:super|[A-Za-z_][A-Za-z0-9_]*))*)(::\{([^;]*?)\}|::)?',txt):
          base=mt.group(1)
          if mt.group(2) is None and '::' not in base: continue  # a bare `crate`, `super` or `self`
          targets=[base]
          if mt.group(3) is not None:
              targets=[]
              for item in re.split(r',',mt.group(3)):
                  item=item.strip().split(' as ')[0].strip()
                  if item=='self': targets.append(base)
                  elif item: targets.append(base+'::'+item.split('::{')[0])
          for t in targets:
              r=resolve(t,m)
              if r is not None and r!=m: edges.add((m,r))
  # relative uses of child modules: `use child::...` / `pub use child::...` / `child::Item` paths
  for m,p in mods.items():
      if p is None or m.startswith('<bin>'): continue
      txt=re.sub(r'//[^\n]*','',open(p).read())
      cut=txt.find('#[cfg(test)]')
      if cut>=0: txt=txt[:cut]
      children=[k for k in mods if k.startswith(m+'::' if m else '') and k.count('::')==(m.count('::')+1 if m else 0) and k!=m]
      for c in children:
          name=c.split('::')[-1]
          if re.search(r'(?<![:\w])'+name+r'::',txt): edges.add((m,c))
  # SCCs
  import collections
  g=collections.defaultdict(set)
  for a,b in edges: g[a].add(b)
  index={};low={};st=[];on=set();sccs=[];i=[0]
  import sys
  sys.setrecursionlimit(10000)
  def sc(v):
      index[v]=low[v]=i[0];i[0]+=1;st.append(v);on.add(v)
      for w in g[v]:
          if w not in index: sc(w);low[v]=min(low[v],low[w])
          elif w in on: low[v]=min(low[v],index[w])
      if low[v]==index[v]:
          comp=[]
          while True:
              w=st.pop();on.discard(w);comp.append(w)
              if w==v: break
          if len(comp)>1: sccs.append(comp)
  for v in list(mods):
      if v not in index and not v.startswith('<bin>'): sc(v)
  cyc=[(a,b) for (a,b) in edges if (b,a) in edges and a<b]
  print(os.path.relpath(root,top)+':', len(mods), 'modules,', len(edges), 'import edges,', len(sccs), 'cycles (strongly connected groups),', len(cyc), 'mutual pairs')
  for c in sccs: print('  cycle:', sorted(c))
  for a,b in sorted(cyc): print('  mutual:', repr(a), '<->', repr(b))
  return len(sccs)
bad=check(str(top/'core'/'src'), [])+check(str(top/'src'), core_modules())
sys.exit(1 if bad else 0)
