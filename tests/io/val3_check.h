#pragma once

// The well-formedness check of generated VAL3 applications: every file parses as
// XML (TinyXML) with its VAL3 namespace, every program's code starts with "begin", every dio
// link and the tool's ioLink are CS8 links (outputs for do*, inputs for di*).

#include <gtest/gtest.h>
#include <tinyxml.h>

#include <filesystem>
#include <map>
#include <string>

#include "io/controller_io.h"

namespace bodyspace::testing {

// Every file is well-formed XML in its VAL3 namespace and every I/O link is a CS8 one.
inline void CheckVal3Files(const std::map<std::string, std::string>& files, int* links) {
  for (const auto& [name, text] : files) {
    TiXmlDocument doc;
    doc.Parse(text.c_str());
    ASSERT_FALSE(doc.Error()) << name << ": " << doc.ErrorDesc() << " at line " << doc.ErrorRow();
    const TiXmlElement* root = doc.RootElement();
    ASSERT_NE(root, nullptr) << name;
    const std::string ns = root->Attribute("xmlns") ? root->Attribute("xmlns") : "";
    const std::string ext = std::filesystem::path(name).extension().string();
    const std::string expected = ext == ".pjx"   ? "Project/3"
                                 : ext == ".dtx" ? "Data/2"
                                                 : "Program/2";
    EXPECT_EQ(ns, "http://www.staubli.com/robotics/VAL3/" + expected) << name;
    if (ext == ".pgx") {
      const TiXmlElement* code = root->FirstChildElement("Program")
                                     ? root->FirstChildElement("Program")->FirstChildElement("Code")
                                     : nullptr;
      ASSERT_NE(code, nullptr) << name;
      ASSERT_NE(code->GetText(), nullptr) << name;
      EXPECT_EQ(std::string(code->GetText()).rfind("begin", 0), 0u) << name;
    }
    if (ext != ".dtx") continue;
    for (const TiXmlElement* data = root->FirstChildElement("Datas")->FirstChildElement("Data");
         data != nullptr; data = data->NextSiblingElement("Data")) {
      const std::string type = data->Attribute("type");
      for (const TiXmlElement* v = data->FirstChildElement("Value"); v != nullptr;
           v = v->NextSiblingElement("Value")) {
        if (type == "dio") {
          const std::string link = v->Attribute("link");
          const std::string data_name = data->Attribute("name");
          EXPECT_TRUE(data_name.rfind("do", 0) == 0 ? io::IsCs8OutputLink(link)
                                                    : io::IsCs8InputLink(link))
              << name << " " << data_name << ": " << link;
          ++*links;
        }
        if (type == "tool") {
          EXPECT_TRUE(io::IsCs8OutputLink(v->Attribute("ioLink"))) << v->Attribute("ioLink");
          ++*links;
        }
      }
    }
  }
}

}  // namespace bodyspace::testing
